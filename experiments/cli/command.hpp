#pragma once
/// \file command.hpp
/// Sub-command registry of the `swarmform` CLI. Each cmd_*.cpp registers itself with a
/// static `CommandRegistration`, so adding a command touches only its own file.
#include <CLI/CLI.hpp>
#include <functional>
#include <stdexcept>
#include <string>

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

}  // namespace swarmform::cli
