#pragma once

#include <CLI/CLI.hpp>
#include <memory>

namespace gd::cli {

// `gdbench survey make DIR` and `gdbench survey ingest DIR FILE...` (see
// results/survey.h). Kept out of main.cc so the survey's options live beside
// their handler: the constructor adds the subcommands to `app`, and after
// app.parse() the caller runs Run() when parsed().
class SurveyCommands {
 public:
  explicit SurveyCommands(CLI::App& app);

  bool parsed() const;
  // 0 on success. Bad input (a rating file with problems, no run folder, ...)
  // throws gd::results::ResultsError, which main maps to exit code 2.
  int Run() const;

 private:
  struct State;
  std::shared_ptr<State> state_;  // the option values CLI11 writes into, at a stable address
};

}  // namespace gd::cli
