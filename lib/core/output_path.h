// Output paths, checked before a long run: a run of minutes or hours should not end on a
// mistyped -o, with its results lost.
#pragma once

#include <filesystem>

namespace clinker {

// Throws FileError("<output>: the directory <dir> does not exist") unless the directory that
// `output` goes into exists (the current one for a bare file name). Creates nothing.
void check_output_directory(const std::filesystem::path& output);

}  // namespace clinker
