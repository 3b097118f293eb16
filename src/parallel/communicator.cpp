#include "gravel/parallel/communicator.hpp"

#include <limits>
#include <string>
#include <utility>

#include "gravel/core/error.hpp"

namespace gravel::parallel {

int checked_count(std::size_t elements, int scalars_per_element) {
  const std::size_t scalars = elements * static_cast<std::size_t>(scalars_per_element);
  if (scalars > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw Error("an MPI message of " + std::to_string(scalars) + " values exceeds MPI's 2^31 - 1 limit.");
  return static_cast<int>(scalars);
}

Communicator::Communicator(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

Communicator Communicator::split(int color, int key) const {
  MPI_Comm out = MPI_COMM_NULL;
  MPI_Comm_split(comm_, color < 0 ? MPI_UNDEFINED : color, key, &out);
  Communicator c(MPI_COMM_SELF);
  if (out == MPI_COMM_NULL) {
    c.comm_ = MPI_COMM_NULL;
    c.rank_ = -1;
    c.size_ = 0;
    return c;
  }
  c.comm_ = out;
  c.owned_ = true;
  MPI_Comm_rank(out, &c.rank_);
  MPI_Comm_size(out, &c.size_);
  return c;
}

Communicator::~Communicator() {
  if (owned_ && comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
}

Communicator::Communicator(Communicator&& other) noexcept
    : comm_(std::exchange(other.comm_, MPI_COMM_NULL)),
      owned_(std::exchange(other.owned_, false)),
      rank_(other.rank_),
      size_(other.size_) {}

Communicator& Communicator::operator=(Communicator&& other) noexcept {
  if (this != &other) {
    if (owned_ && comm_ != MPI_COMM_NULL) MPI_Comm_free(&comm_);
    comm_ = std::exchange(other.comm_, MPI_COMM_NULL);
    owned_ = std::exchange(other.owned_, false);
    rank_ = other.rank_;
    size_ = other.size_;
  }
  return *this;
}

void Communicator::barrier() const {
  MPI_Barrier(comm_);
}

std::vector<int> Communicator::all_to_all_counts(std::span<const int> send_counts) const {
  std::vector<int> out(static_cast<std::size_t>(size_));
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, out.data(), 1, MPI_INT, comm_);
  return out;
}

void Communicator::broadcast(std::string& text, int root) const {
  unsigned long long n = text.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, root, comm_);
  text.resize(n);
  MPI_Bcast(text.data(), static_cast<int>(n), MPI_CHAR, root, comm_);
}

Environment::Environment(int& argc, char**& argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  // Errors come back as return codes / our own checks, never as MPI's default abort.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
}

Environment::~Environment() {
  MPI_Finalize();
}

}  // namespace gravel::parallel
