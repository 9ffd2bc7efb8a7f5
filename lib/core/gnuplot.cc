#include "core/gnuplot.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <cstdio>
#include <memory>

#include "core/error.h"

namespace clinker {

std::string gnuplot_quote(const std::filesystem::path& path) {
  std::string out = "'";
  for (char c : path.string()) {
    out += c;
    if (c == '\'') out += '\'';
  }
  return out + "'";
}

void check_figure_directory(const std::filesystem::path& path) {
  const std::filesystem::path dir = path.parent_path();
  if (!dir.empty() && !std::filesystem::is_directory(dir)) {
    throw FileError(fmt::format("{}: cannot write the figure: {} is not a directory", path.string(),
                                dir.string()));
  }
}

std::ofstream open_figure_file(const std::filesystem::path& path) {
  check_figure_directory(path);
  std::ofstream out(path);
  if (!out) throw FileError(fmt::format("{}: cannot write the figure's file", path.string()));
  return out;
}

bool run_gnuplot(const std::filesystem::path& script) {
  std::string quoted = "'";
  for (char c : script.string()) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  quoted += "'";
  const std::string command = fmt::format("gnuplot {} 2>&1", quoted);
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(command.c_str(), "r"), ::pclose);
  if (!pipe) {
    spdlog::warn("gnuplot could not be started; plots not written (script {})", script.string());
    return false;
  }
  std::string output;
  std::array<char, 512> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe.get())) output += buffer.data();
  const int status = ::pclose(pipe.release());
  if (status != 0) {
    spdlog::warn("gnuplot failed (status {}) on {}: {}", status, script.string(), output);
    return false;
  }
  return true;
}

}  // namespace clinker
