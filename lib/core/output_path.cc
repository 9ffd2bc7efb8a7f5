#include "core/output_path.h"

#include <fmt/format.h>

#include "core/error.h"

namespace clinker {

void check_output_directory(const std::filesystem::path& output) {
  const std::filesystem::path parent = std::filesystem::absolute(output).parent_path();
  if (!std::filesystem::is_directory(parent)) {
    throw FileError(
        fmt::format("{}: the directory {} does not exist", output.string(), parent.string()));
  }
}

}  // namespace clinker
