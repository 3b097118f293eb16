// parallel: a thin, typed layer over MPI. No physics here; every other module talks MPI through it.
#pragma once

#include <mpi.h>

#include <complex>
#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "gravel/core/vec3.hpp"

namespace gravel::parallel {

/// The MPI datatype of a scalar element type; Vec3 travels as 3 doubles.
template <class T>
MPI_Datatype mpi_type() {
  if constexpr (std::is_same_v<T, double>)
    return MPI_DOUBLE;
  else if constexpr (std::is_same_v<T, float>)
    return MPI_FLOAT;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return MPI_INT32_T;
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return MPI_INT64_T;
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return MPI_UINT64_T;
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return MPI_UINT32_T;
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return MPI_UINT8_T;
  else if constexpr (std::is_same_v<T, char>)
    return MPI_CHAR;
  else if constexpr (std::is_same_v<T, long long>)
    return MPI_LONG_LONG;
  else if constexpr (std::is_same_v<T, unsigned long long>)
    return MPI_UNSIGNED_LONG_LONG;
  else
    static_assert(sizeof(T) == 0, "no MPI datatype for this type");
}

/// Scalars per element: 3 for Vec3, 1 otherwise.
template <class T>
struct Elements {
  using scalar = T;
  static constexpr int count = 1;
};
template <>
struct Elements<Vec3> {
  using scalar = double;
  static constexpr int count = 3;
};

/// MPI counts are int: a message of more than 2^31 - 1 scalars (16 GiB of doubles) must be split by the
/// caller. Throws rather than silently truncating.
int checked_count(std::size_t elements, int scalars_per_element);

/// A communicator handle. Does not own MPI_COMM_WORLD; owns (and frees) communicators it splits off.
class Communicator {
 public:
  explicit Communicator(MPI_Comm comm = MPI_COMM_WORLD);
  ~Communicator();
  Communicator(const Communicator&) = delete;
  Communicator& operator=(const Communicator&) = delete;
  Communicator(Communicator&& other) noexcept;
  Communicator& operator=(Communicator&& other) noexcept;

  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }
  [[nodiscard]] bool is_root() const { return rank_ == 0; }
  [[nodiscard]] MPI_Comm raw() const { return comm_; }

  void barrier() const;

  /// The ranks with the same `color` as a new communicator (owned, freed on destruction), ordered by `key`.
  /// A negative color takes no part: the result is then a null communicator (valid() == false).
  [[nodiscard]] Communicator split(int color, int key) const;
  [[nodiscard]] bool valid() const { return comm_ != MPI_COMM_NULL; }

  /// Collective reductions over all ranks (every rank gets the result).
  template <class T>
  [[nodiscard]] T sum(T value) const {
    return reduce(value, MPI_SUM);
  }
  template <class T>
  [[nodiscard]] T max(T value) const {
    return reduce(value, MPI_MAX);
  }
  template <class T>
  [[nodiscard]] T min(T value) const {
    return reduce(value, MPI_MIN);
  }
  template <class T>
  void sum_in_place(std::span<T> values) const {
    reduce_in_place(values, MPI_SUM);
  }
  template <class T>
  void max_in_place(std::span<T> values) const {
    reduce_in_place(values, MPI_MAX);
  }
  [[nodiscard]] bool any(bool flag) const { return reduce<int>(flag ? 1 : 0, MPI_MAX) != 0; }

  /// Sum of `value` over the ranks below this one (0 on rank 0).
  template <class T>
  [[nodiscard]] T exclusive_prefix_sum(T value) const;

  /// Every rank's `value`, indexed by rank.
  template <class T>
  [[nodiscard]] std::vector<T> all_gather(T value) const;

  /// Concatenation of every rank's `values`, in rank order.
  template <class T>
  [[nodiscard]] std::vector<T> all_gather_v(std::span<const T> values) const;

  /// Root's value on every rank.
  template <class T>
  void broadcast(T& value, int root = 0) const;
  template <class T>
  void broadcast(std::vector<T>& values, int root = 0) const;
  void broadcast(std::string& text, int root = 0) const;

  /// Sends `send` to rank `to` and receives from rank `from` into `receive` (resized to fit).
  template <class T>
  void send_receive(std::span<const T> send, int to, std::vector<T>& receive, int from, int tag = 0) const;

  /// Personalised all-to-all exchange of a buffer already in destination order: send_counts[r] elements
  /// (starting at the sum of the earlier counts) go to rank r; receive_counts[r] come from rank r (as
  /// exchanged beforehand, e.g. with all_to_all_counts). Returns what arrived, in rank order.
  template <class T>
  [[nodiscard]] std::vector<T> all_to_all_v(std::span<const T> send, std::span<const int> send_counts,
                                            std::span<const int> receive_counts) const;
  /// Everyone's element counts for everyone: result[r] = what rank r will send to this rank.
  [[nodiscard]] std::vector<int> all_to_all_counts(std::span<const int> send_counts) const;

  /// Personalised all-to-all exchange: send[r] goes to rank r; returns what each rank sent here,
  /// concatenated in rank order, with `received_counts[r]` elements from rank r.
  template <class T>
  [[nodiscard]] std::vector<T> all_to_all_v(const std::vector<std::vector<T>>& send,
                                            std::vector<int>* received_counts = nullptr) const;

 private:
  template <class T>
  T reduce(T value, MPI_Op op) const;
  template <class T>
  void reduce_in_place(std::span<T> values, MPI_Op op) const;

  MPI_Comm comm_ = MPI_COMM_NULL;
  bool owned_ = false;
  int rank_ = 0;
  int size_ = 1;
};

/// MPI_Init_thread / MPI_Finalize for the lifetime of main(). Threads: MPI calls come from the master
/// thread only (OpenMP regions never call MPI).
class Environment {
 public:
  Environment(int& argc, char**& argv);
  ~Environment();
  Environment(const Environment&) = delete;
  Environment& operator=(const Environment&) = delete;
};

// ---- template definitions -----------------------------------------------------------------------------

template <class T>
T Communicator::reduce(T value, MPI_Op op) const {
  T result{};
  MPI_Allreduce(&value, &result, 1, mpi_type<T>(), op, comm_);
  return result;
}

template <class T>
void Communicator::reduce_in_place(std::span<T> values, MPI_Op op) const {
  using E = Elements<std::remove_const_t<T>>;
  MPI_Allreduce(MPI_IN_PLACE, values.data(), checked_count(values.size(), E::count),
                mpi_type<typename E::scalar>(), op, comm_);
}

template <class T>
T Communicator::exclusive_prefix_sum(T value) const {
  T result{};
  MPI_Exscan(&value, &result, 1, mpi_type<T>(), MPI_SUM, comm_);
  if (rank_ == 0) result = T{};  // MPI leaves rank 0's result undefined
  return result;
}

template <class T>
std::vector<T> Communicator::all_gather(T value) const {
  std::vector<T> out(static_cast<std::size_t>(size_));
  using E = Elements<T>;
  MPI_Allgather(&value, E::count, mpi_type<typename E::scalar>(), out.data(), E::count,
                mpi_type<typename E::scalar>(), comm_);
  return out;
}

template <class T>
std::vector<T> Communicator::all_gather_v(std::span<const T> values) const {
  using E = Elements<std::remove_const_t<T>>;
  const std::vector<int> counts = all_gather<int>(checked_count(values.size(), E::count));
  std::vector<int> displs(counts.size(), 0);
  long long total = 0;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    displs[r] = checked_count(static_cast<std::size_t>(total), 1);
    total += counts[r];
  }
  std::vector<std::remove_const_t<T>> out(static_cast<std::size_t>(total / E::count));
  MPI_Allgatherv(values.data(), checked_count(values.size(), E::count), mpi_type<typename E::scalar>(),
                 out.data(), counts.data(), displs.data(), mpi_type<typename E::scalar>(), comm_);
  return out;
}

template <class T>
void Communicator::broadcast(T& value, int root) const {
  using E = Elements<T>;
  MPI_Bcast(&value, E::count, mpi_type<typename E::scalar>(), root, comm_);
}

template <class T>
void Communicator::broadcast(std::vector<T>& values, int root) const {
  using E = Elements<T>;
  unsigned long long n = values.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, root, comm_);
  values.resize(n);
  MPI_Bcast(values.data(), checked_count(n, E::count), mpi_type<typename E::scalar>(), root, comm_);
}

template <class T>
void Communicator::send_receive(std::span<const T> send, int to, std::vector<T>& receive, int from,
                                int tag) const {
  using E = Elements<T>;
  unsigned long long n_send = send.size();
  unsigned long long n_receive = 0;
  MPI_Sendrecv(&n_send, 1, MPI_UNSIGNED_LONG_LONG, to, tag, &n_receive, 1, MPI_UNSIGNED_LONG_LONG, from, tag,
               comm_, MPI_STATUS_IGNORE);
  receive.resize(n_receive);
  MPI_Sendrecv(send.data(), checked_count(n_send, E::count), mpi_type<typename E::scalar>(), to, tag + 1,
               receive.data(), checked_count(n_receive, E::count), mpi_type<typename E::scalar>(), from,
               tag + 1, comm_, MPI_STATUS_IGNORE);
}

template <class T>
std::vector<T> Communicator::all_to_all_v(const std::vector<std::vector<T>>& send,
                                          std::vector<int>* received_counts) const {
  using E = Elements<T>;
  std::vector<int> send_counts(static_cast<std::size_t>(size_)), send_displs(send_counts.size());
  std::vector<T> flat;
  for (int r = 0; r < size_; ++r) {
    send_displs[r] = checked_count(flat.size(), E::count);
    send_counts[r] = checked_count(send[r].size(), E::count);
    flat.insert(flat.end(), send[r].begin(), send[r].end());
  }
  std::vector<int> receive_counts(send_counts.size()), receive_displs(send_counts.size());
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, receive_counts.data(), 1, MPI_INT, comm_);
  long long total = 0;
  for (int r = 0; r < size_; ++r) {
    receive_displs[r] = checked_count(static_cast<std::size_t>(total), 1);
    total += receive_counts[r];
  }
  std::vector<T> out(static_cast<std::size_t>(total / E::count));
  MPI_Alltoallv(flat.data(), send_counts.data(), send_displs.data(), mpi_type<typename E::scalar>(),
                out.data(), receive_counts.data(), receive_displs.data(), mpi_type<typename E::scalar>(),
                comm_);
  if (received_counts) {
    received_counts->resize(receive_counts.size());
    for (std::size_t r = 0; r < receive_counts.size(); ++r)
      (*received_counts)[r] = receive_counts[r] / E::count;
  }
  return out;
}

template <class T>
std::vector<T> Communicator::all_to_all_v(std::span<const T> send, std::span<const int> send_counts,
                                          std::span<const int> receive_counts) const {
  using E = Elements<T>;
  const auto P = static_cast<std::size_t>(size_);
  std::vector<int> sc(P), sd(P), rc(P), rd(P);
  std::size_t s_total = 0, r_total = 0;
  for (std::size_t r = 0; r < P; ++r) {
    sc[r] = checked_count(static_cast<std::size_t>(send_counts[r]), E::count);
    sd[r] = checked_count(s_total, E::count);
    s_total += static_cast<std::size_t>(send_counts[r]);
    rc[r] = checked_count(static_cast<std::size_t>(receive_counts[r]), E::count);
    rd[r] = checked_count(r_total, E::count);
    r_total += static_cast<std::size_t>(receive_counts[r]);
  }
  std::vector<T> out(r_total);
  MPI_Alltoallv(send.data(), sc.data(), sd.data(), mpi_type<typename E::scalar>(), out.data(), rc.data(),
                rd.data(), mpi_type<typename E::scalar>(), comm_);
  return out;
}

}  // namespace gravel::parallel
