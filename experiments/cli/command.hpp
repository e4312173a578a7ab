#pragma once
/// \file command.hpp
/// Sub-command registry of the `swarmform` CLI. Each cmd_*.cpp registers itself with a
/// static `CommandRegistration`, so adding a command touches only its own file.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace swarmform::cli {

/// A usage or input error: printed as "swarmform: error: <what>", exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Adds one sub-command to the application (called once, in name order).
using CommandSetup = std::function<void(CLI::App& app)>;

/// Registers `setup` under `name` at static-initialisation time.
struct CommandRegistration {
  CommandRegistration(std::string name, CommandSetup setup);
};

/// The process's argv, set by main() before parsing (recorded in manifest.json).
const std::vector<std::string>& invocation();

/// Writes a command's whole output to stdout at once (commands compute everything first, so
/// an error leaves no partial output); throws when stdout cannot take it.
inline void write_stdout(const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0)
    throw std::runtime_error("standard output: write error (disk full or closed pipe?)");
}

}  // namespace swarmform::cli
