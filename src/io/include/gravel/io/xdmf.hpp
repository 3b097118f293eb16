// io: XDMF sidecars that let ParaView / VisIt open gravel HDF5 snapshots, one per snapshot and one temporal
// series. Knows XML and file paths; the HDF5 data itself is written by snapshot.hpp.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gravel/parallel/communicator.hpp"

namespace gravel::io {

/// One dataset of a snapshot as XDMF sees it.
struct XdmfDataset {
  std::string name;                   // HDF5 dataset at the root: "/<name>"
  std::size_t components = 1;         // 1: Scalar attribute [N]; 3: Vector attribute [N, 3]
  std::string number_type = "Float";  // XDMF NumberType: Float, Int, UInt
  int precision = 8;                  // bytes
};

/// One snapshot: its HDF5 file, time and datasets. `position` is the Geometry, every other dataset an
/// Attribute of the particles (Polyvertex topology: one vertex per particle).
struct XdmfGrid {
  std::string h5_path;  // as the writer named it (absolute or relative to the working directory)
  double time = 0.0;    // s
  std::uint64_t n_particles = 0;
  std::vector<XdmfDataset> datasets;
};

/// "<dir>/snap_000100.xmf" for "<dir>/snap_000100.h5" (replaces .h5/.hdf5, else appends .xmf).
[[nodiscard]] std::string xdmf_path_for(const std::string& h5_path);

/// The complete Xdmf 3 document for `grids` (one grid: a Uniform grid; several: a temporal Collection), with
/// HDF5 references relative to `xmf_dir`, the directory the document will be stored in.
[[nodiscard]] std::string render_xdmf(const std::vector<XdmfGrid>& grids, const std::string& xmf_dir);

/// Writes render_xdmf({grid}) to `xmf_path` atomically, on the calling rank.
void write_xdmf(const std::string& xmf_path, const XdmfGrid& grid);

/// A temporal series file (e.g. "<dir>/snapshots.xmf") over all snapshots written so far, which ParaView
/// opens as one time-dependent data set. The caller add()s each snapshot and write()s after it.
class XdmfSeries {
 public:
  explicit XdmfSeries(std::string xmf_path) : path_(std::move(xmf_path)) {}
  /// Adds a snapshot; one with the same HDF5 file replaces the old entry. Entries stay sorted by time.
  void add(XdmfGrid grid);
  /// Collective: rank 0 rewrites the series file atomically; every rank returns or throws the same IoError.
  void write(const parallel::Communicator& comm) const;
  [[nodiscard]] const std::vector<XdmfGrid>& grids() const { return grids_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::vector<XdmfGrid> grids_;
};

/// One HDF5 dataset an .xmf file points to.
struct XdmfReference {
  std::string h5_file;                    // resolved against the .xmf's directory
  std::string dataset;                    // without the leading '/'
  std::vector<std::uint64_t> dimensions;  // from Dimensions="N 3"
  std::string number_type;
  int precision = 0;
};

/// Every HeavyData reference in `xmf_path`, in document order (for checking an .xmf against its HDF5
/// file). Throws IoError naming the file if it cannot be read or a DataItem is malformed.
[[nodiscard]] std::vector<XdmfReference> xdmf_references(const std::string& xmf_path);

}  // namespace gravel::io
