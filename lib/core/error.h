// Errors a user can cause. The CLI turns each into one line on stderr and an exit status.
//
// Programming errors (broken invariants) are not errors of this kind: they use CLINKER_CHECK
// (core/check.h), which aborts with the file and line.
#pragma once

#include <stdexcept>
#include <string>

namespace clinker {

// Base of every user-facing error. what() is the whole message, ready to print.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  // Process exit status the CLI uses for this error.
  virtual int exit_code() const { return 1; }
};

// A value with a unit that could not be parsed, or has the wrong dimension.
class UnitError : public Error {
 public:
  using Error::Error;
};

// A config file or --set override that breaks the schema: unknown key, wrong type, out of range.
class ConfigError : public Error {
 public:
  using Error::Error;
};

// An input or output file that is missing, foreign, corrupt or cannot be written.
class FileError : public Error {
 public:
  using Error::Error;
};

// A feature that is designed but not built yet. Exit status 2, as for unknown subcommands.
class NotImplementedError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return 2; }
};

// A fit that did not reach its tolerances or did not converge: the outputs hold the best (or
// last) point; exit status 3 (`clinker calibrate material`, `clinker calibrate pbm`).
class FitFailedError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return 3; }
};

// A simulation whose state stopped being finite (a NaN or an infinity in a particle or a
// wall's power): every later step would be too, so the run stops and writes nothing; exit
// status 4 (`clinker mill run`).
class DivergedError : public Error {
 public:
  using Error::Error;
  int exit_code() const override { return 4; }
};

}  // namespace clinker
