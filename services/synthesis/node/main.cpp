// svr_synthesis: the virtual world's objects composited into the real camera image (DVSN).
#include <CLI/CLI.hpp>

#include <atomic>
#include <iostream>
#include <stdexcept>

#include "svr/base/cli.h"
#include "svr/base/logging.h"
#include "svr/base/shutdown.h"
#include "synthesis_node.h"

int main(int argc, char** argv) {
  svr::ShutdownSignal shutdown;
  CLI::App app{"svr_synthesis: virtual objects composited into the real camera image (DVSN)"};
  svr::CommonOptions common;
  svr::AddCommonOptions(app, common);
  std::string matcher;
  app.add_option("--matcher", matcher, "none | sift_bf | kaze_bf | ecc | nc (overrides the config)")
      ->check(CLI::IsMember({"none", "sift_bf", "kaze_bf", "ecc", "nc"}));
  bool wall_clock = false;
  app.add_flag("--wall-clock", wall_clock, "use the system clock instead of /clock");
  std::string save_dir;
  int save_every = 50;
  CLI::Option* save_dir_option =
      app.add_option("--save-dir", save_dir, "write every N-th AR image and its real frame here as PNG");
  app.add_option("--save-every", save_every, "N for --save-dir (default 50)")
      ->check(CLI::PositiveNumber)
      ->needs(save_dir_option);
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;
  return svr::ExitCodeOf([&] {
    svr::InitLogging("svr_synthesis", common.log_level);
    if (common.config_path.empty()) throw std::invalid_argument("--config is required (e.g. deploy/config/synthesis.yaml)");
    svr::synthesis::SynthesisNodeConfig config = svr::synthesis::SynthesisNodeConfig::LoadFile(common.config_path);
    if (!matcher.empty()) config.synthesis.matcher.kind = svr::synthesis::MatcherKindFromString(matcher);
    config.save_dir = save_dir;
    config.save_every = save_every;
    svr::dds::NodeOptions options;
    options.name = "svr_synthesis";
    options.use_sim_time = !wall_clock;
    svr::dds::Node node(options);
    svr::synthesis::SynthesisNode synthesis(node, config);
    svr::RunUntilShutdown(shutdown, [&](const std::atomic<bool>& stop) { synthesis.Run(stop); });
    const svr::synthesis::SynthesisRunStats s = synthesis.Stats();
    std::cout << "| synthesis | " << svr::synthesis::ToString(config.synthesis.matcher.kind)
              << (config.synthesis.use_motion_filter ? " + MAAF" : "") << " |\n|---|---|\n| AR frames | " << s.composited
              << " (" << s.fallbacks << " with a fallback transform) |\n| paired / unpaired real / unpaired virtual | "
              << s.pairing.paired << " / " << s.pairing.unpaired_real << " / " << s.pairing.unpaired_virtual
              << " |\n| skipped busy / rejected input / failed | " << s.skipped_busy << " / " << s.rejected_input
              << " / " << s.failed << " |\n| mean time per AR frame | " << s.mean_total_ms << " ms |\n";
    if (!config.save_dir.empty()) std::cout << "| AR frames saved | " << s.saved << " in " << config.save_dir << " |\n";
    std::cout << std::flush;
    return 0;
  });
}
