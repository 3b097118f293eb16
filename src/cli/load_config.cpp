#include "gravel/cli/load_config.hpp"

#include "gravel/config/load.hpp"
#include "gravel/parallel/agree.hpp"

namespace gravel::cli {

std::string shared_text(const std::string& path, const parallel::Communicator& comm) {
  std::string text;
  parallel::agree(comm, [&] {
    if (comm.is_root()) text = config::read_text_file(path);
  });
  comm.broadcast(text);
  return text;
}

config::Config load_config(const std::string& path, const std::vector<std::string>& overrides,
                           const parallel::Communicator& comm) {
  const std::string text = shared_text(path, comm);
  config::Config config;
  parallel::agree(comm, [&] { config = config::parse(text, path, overrides); });
  return config;
}

config::Handoff load_handoff_config(const std::string& path, const std::vector<std::string>& overrides,
                                    const parallel::Communicator& comm) {
  const std::string text = shared_text(path, comm);
  config::Handoff handoff;
  parallel::agree(comm, [&] { handoff = config::parse_handoff(text, path, overrides); });
  return handoff;
}

}  // namespace gravel::cli
