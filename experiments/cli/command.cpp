/// The verb registry both binaries share (command.hpp): collects the registered
/// sub-commands and turns every error into one clear message and a non-zero exit status.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "command.hpp"
#include "swarmform/experiments/output_folder.hpp"

namespace swarmform::cli {
namespace {
std::vector<std::string>& mutable_invocation() {
  static std::vector<std::string> argv;  // written once by main(), before any command runs
  return argv;
}
std::map<std::string, CommandSetup>& registry() {
  static std::map<std::string, CommandSetup> commands;  // ordered: stable --help listing
  return commands;
}
}  // namespace

const std::vector<std::string>& invocation() { return mutable_invocation(); }

CommandRegistration::CommandRegistration(std::string name, CommandSetup setup) {
  registry().emplace(std::move(name), std::move(setup));
}

namespace {
/// "list, merge, run, ..." in the registry's (alphabetical) order.
std::string command_list() {
  std::string names;
  for (const auto& entry : registry()) names += (names.empty() ? "" : ", ") + entry.first;
  return names;
}

/// Prints a usage error the way every other error is printed; returns exit status 2.
int usage_error(const Program& program, const std::string& message, const std::string& command) {
  const std::string help = program.name + (command.empty() ? "" : " " + command) + " --help";
  std::fprintf(stderr, "swarmform: error: %s%s (see `%s`)\n",
               command.empty() ? "" : (command + ": ").c_str(), message.c_str(), help.c_str());
  return 2;
}
}  // namespace

int run_program(const Program& program, int argc, char** argv) {
  // A closed stdin, stdout or stderr would hand its number to the next open(): the lock file or
  // runs.jsonl would then receive the messages meant for stderr. Park /dev/null there first.
  for (int fd = 0; fd <= 2; ++fd)
    if (fcntl(fd, F_GETFD) == -1 && errno == EBADF && open("/dev/null", O_RDWR) != fd) return 2;
  CLI::App app{program.description, program.name};
  app.require_subcommand(1);
  app.set_version_flag("--version", swarmform::experiments::version_text(),
                       "print the version and the commit it was built from, then exit");
  app.footer("Every error prints `swarmform: error: ...` and exits with status 2; `" +
             program.name + " COMMAND --help` lists a command's options.");
  mutable_invocation().assign(argv, argv + argc);
  for (auto& [name, setup] : registry()) setup(app);
  // The verb is checked before CLI11 sees it: CLI11 would answer a missing verb with "A
  // subcommand is required" and an unknown one with "arguments were not expected".
  std::string command;
  if (argc < 2) return usage_error(program, "no command given; commands: " + command_list(), "");
  const std::string first = argv[1];
  if (!first.empty() && first[0] == '-' && first != "-h" && first != "--help" &&
      first != "--version")
    return usage_error(program,
                       "unknown option '" + first +
                           "' (a command's options go after it); "
                           "commands: " +
                           command_list(),
                       "");
  if (first.empty() || first[0] != '-') {
    if (!registry().count(first)) {
      // A verb of the other binary: name its new home rather than only the list.
      const auto moved = program.moved.find(first);
      const std::string home =
          moved == program.moved.end() ? "" : " (it moved: run `" + moved->second + "`)";
      return usage_error(
          program, "unknown command '" + first + "'" + home + "; commands: " + command_list(), "");
    }
    command = first;
  }
  try {
    app.parse(argc, argv);
    // Every command's output ends here: a full disk or a closed pipe must not exit 0 (stdio
    // buffers, so printf/std::cout report it only when flushed).
    std::cout.flush();
    if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout))
      throw std::runtime_error("standard output: write error (" +
                               std::string(std::strerror(errno)) + ")");
  } catch (const CLI::ParseError& e) {
    // --help and --version print and exit 0 (CLI11's exit code 0); every other parse error is
    // a usage error: our prefix, exit status 2 (experiments/README.md), not CLI11's own codes
    // (105 for a failed check, 106 for a conversion, 109 for an unexpected argument).
    if (e.get_exit_code() == 0) {
      const int rc = app.exit(e);
      std::cout.flush();
      if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout)) {
        std::fprintf(stderr, "swarmform: error: standard output: write error (%s)\n",
                     std::strerror(errno));
        return 2;
      }
      return rc;
    }
    if (command.empty() && e.get_name() == "RequiredError")
      return usage_error(program, "no command given; commands: " + command_list(), "");
    return usage_error(program, e.what(), command);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarmform: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
}  // namespace swarmform::cli
