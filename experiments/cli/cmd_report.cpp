/// `swarmform report DIR [--traces TRACES]`: writes DIR/index.html, one self-contained page of
/// the output folder (experiments/page.hpp): provenance, tables, figures, records and a
/// player for every trace in TRACES (default DIR/traces).
#include <cstdio>

#include "command.hpp"
#include "swarmform/experiments/page.hpp"

namespace {

const swarmform::cli::CommandRegistration registration{
    "report", [](CLI::App& app) {
      auto* cmd = app.add_subcommand(
          "report",
          "write DIR/index.html: one self-contained page (tables, figures, records, a player "
          "for every traced run); opens with no network");
      auto dir = std::make_shared<std::string>();
      auto traces = std::make_shared<std::string>();
      cmd->add_option("DIR", *dir, "output folder of run, reproduce, sweep or merge")
          ->required()
          ->type_name("DIR");
      cmd->add_option("--traces", *traces,
                      "folder of the trace files (--trace of run/reproduce/sweep; default "
                      "DIR/traces)")
          ->type_name("DIR");
      cmd->callback([dir, traces] {
        const std::filesystem::path d = *dir;
        const auto page = swarmform::experiments::write_html_report(
            d, traces->empty() ? d / "traces" : std::filesystem::path(*traces));
        swarmform::cli::write_stdout(page.string() + "\n");
      });
    }};

}  // namespace
