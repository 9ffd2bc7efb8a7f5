// Plots through gnuplot (Debian gnuplot-nox): a script file is written beside the figure so a
// user can restyle and rerun it, then gnuplot renders SVG. A missing or failing gnuplot is a
// warning, not an error: the numbers are in the data files anyway.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace clinker {

// Runs `gnuplot script`; returns false (after logging a warning with gnuplot's output) when
// gnuplot is missing or fails.
bool run_gnuplot(const std::filesystem::path& script);

// Opens one of a figure's files (its data or script) for writing. Throws FileError naming the
// file and the reason (its directory is missing, or it cannot be written), so that a command
// stops with a clear error instead of leaving gnuplot to fail with a warning.
std::ofstream open_figure_file(const std::filesystem::path& path);

// The directory check of open_figure_file alone, for a command to make before its work, so that
// it fails early without creating a file.
void check_figure_directory(const std::filesystem::path& path);

// Quotes a path for a gnuplot string literal ('...', with ' doubled).
std::string gnuplot_quote(const std::filesystem::path& path);

}  // namespace clinker
