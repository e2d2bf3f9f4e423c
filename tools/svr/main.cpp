// svr: inspect an SVR (or any ROS 2 / Fast DDS) domain from the command line.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>

#include "svr/base/cli.h"
#include "svr/base/logging.h"
#include "svr/base/shutdown.h"
#include "svr/dds/topics.h"
#include "bag_commands.h"
#include "cil_commands.h"
#include "dataset_commands.h"
#include "parameter_commands.h"
#include "plot_commands.h"
#include "synthesis_commands.h"
#include "topic_commands.h"
#include "train_commands.h"
#include "world_commands.h"

namespace {

void AddStreamOptions(CLI::App& command, svr::cli::StreamOptions& options) {
  command.add_option("topic", options.topic, "ROS 2 topic name, e.g. /svr/real/imu")->required();
  svr::FiniteIn(command.add_option("--duration", options.duration_s, "stop after this many seconds"), 0, 1e7);
  svr::FiniteIn(command.add_option("--timeout", [&options](const CLI::results_t& r) {
    options.discovery_timeout = std::chrono::milliseconds(std::llround(std::stod(r.at(0)) * 1000));
    return true;
  }, "seconds to wait for a writer of the topic, and with echo --count for each next sample (default 5)"), 0, 1e6);
  command.add_flag("--reliable", options.reliable, "subscribe reliable instead of best effort");
  command.add_flag("--transient-local", options.transient_local, "also receive latched samples (implies --reliable)");
}

}  // namespace

int main(int argc, char** argv) {
  svr::ShutdownSignal shutdown;  // first: every thread started later inherits the signal mask
  CLI::App app{"svr: inspect topics and nodes on the DDS domain (SVR_DOMAIN_ID, else ROS_DOMAIN_ID, else 0)"};
  app.require_subcommand(1);
  std::string log_level;
  std::optional<int> domain;
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, critical, off");
  app.add_option("--domain", domain, "DDS domain id (overrides SVR_DOMAIN_ID / ROS_DOMAIN_ID)")->check(CLI::Range(0, 232));

  svr::cli::GraphOptions graph;
  double wait_s = 2.0;
  svr::cli::StreamOptions stream;

  CLI::App* topic = app.add_subcommand("topic", "topics on the domain");
  topic->require_subcommand(1);
  CLI::App* list = topic->add_subcommand("list", "topics with their types and writer/reader counts");
  svr::FiniteIn(list->add_option("--wait", wait_s, "seconds to listen for discovery (default 2)"), 0, 3600);
  list->add_flag("--dds", graph.show_dds_names, "also show DDS topic and type names");

  CLI::App* echo = topic->add_subcommand("echo", "print samples, decoded");
  AddStreamOptions(*echo, stream);
  echo->add_option("--count", stream.count, "stop after this many samples")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1000000000000}));
  echo->add_option("--max-elements", stream.max_elements, "summarise arrays longer than this (default 32)");

  CLI::App* hz = topic->add_subcommand("hz", "publishing rate");
  AddStreamOptions(*hz, stream);
  hz->add_option("--window", stream.window, "samples in the statistics window (default 10000)")
      ->check(CLI::Range(std::size_t{2}, std::size_t{10'000'000}));

  CLI::App* bw = topic->add_subcommand("bw", "bandwidth");
  AddStreamOptions(*bw, stream);

  CLI::App* node = app.add_subcommand("node", "nodes (DDS participants) on the domain");
  node->require_subcommand(1);
  CLI::App* node_list = node->add_subcommand("list", "node names");
  svr::FiniteIn(node_list->add_option("--wait", wait_s, "seconds to listen for discovery (default 2)"), 0, 3600);

  CLI::App* world = app.add_subcommand("world", "pictures of the world engine");
  world->require_subcommand(1);
  svr::cli::RenderOptions render;
  CLI::App* world_render = world->add_subcommand("render", "camera views of both worlds and a top-down map with a lidar scan");
  world_render->add_option("world", render.world_path, "world file (deploy/worlds/...)")->required()->check(CLI::ExistingFile);
  world_render->add_option("--physical", render.physical_path, "perturbation file: also render the physical world")
      ->check(CLI::ExistingFile);
  svr::FiniteIn(world_render->add_option("--x", render.x, "base x in the twin frame (m)"), -1e6, 1e6);
  svr::FiniteIn(world_render->add_option("--y", render.y, "base y in the twin frame (m)"), -1e6, 1e6);
  svr::FiniteIn(world_render->add_option("--yaw", render.yaw_deg, "base yaw (deg)"), -3600, 3600);
  world_render->add_option("--width", render.width, "image width (px)")->check(CLI::Range(16, 4096));
  world_render->add_option("--height", render.height, "image height (px)")->check(CLI::Range(16, 4096));
  world_render->add_option("--out", render.out_dir, "output folder (default out/world)");
  world_render->add_flag("--agents", render.agents, "also render a vehicle and a pedestrian agent ahead of the base");
  world_render->add_option("--vehicle-livery", render.vehicle_livery, "livery of that vehicle (default red)");
  world_render->add_option("--pedestrian-livery", render.pedestrian_livery, "livery of that pedestrian (default blue_jeans)");
  svr::cli::ScenarioOptions scenario;
  CLI::App* world_scenario = world->add_subcommand("scenario", "run a scenario in the loop harness with the expert, save frames");
  world_scenario->add_option("scenario", scenario.scenario_path, "scenario file (deploy/scenarios/...)")
      ->required()->check(CLI::ExistingFile);
  world_scenario->add_option("--out", scenario.out_dir, "output folder (default out/scenario)");
  world_scenario->add_option("--frame-period", scenario.frame_period_s, "seconds of scenario time per saved frame")
      ->check(CLI::Range(0.02, 100.0));
  world_scenario->add_option("--strip-frames", scenario.strip_frames, "frames in the strip picture")->check(CLI::Range(1, 50));
  world_scenario->add_flag("!--no-camera", scenario.camera, "skip the camera frames");
  world_scenario->add_option("--observation-delay", scenario.observation_delay_s,
                             "the expert sees the world this many seconds late, as on a loaded machine")
      ->check(CLI::Range(0.0, 10.0));
  world_scenario->add_option("--decide-every", scenario.decide_every,
                             "the expert decides every this many control periods (holding in between)")
      ->check(CLI::Range(1, 100));

  svr::cli::DatasetBuildCommand dataset_build;
  CLI::App* dataset = app.add_subcommand("dataset", "training datasets for the CIL policy");
  dataset->require_subcommand(1);
  CLI::App* dataset_build_app = dataset->add_subcommand(
      "build", "the Table II datasets (real, virtual, no_registration, svr, enhanced_svr) from drives of the expert");
  dataset_build_app->add_option("output", dataset_build.output, "folder of the datasets (new, or empty)")->required();
  dataset_build_app->add_option("--scenario", dataset_build.scenarios,
                                "scenario file, repeatable (default: turns, turns_east, cut_in, car_following, red_light of deploy/scenarios)")
      ->check(CLI::ExistingFile);
  dataset_build_app->add_option("--variants", dataset_build.variants, "variants to build (default all)")->delimiter(',');
  dataset_build_app->add_option("--samples", dataset_build.samples, "frames per variant (the paper: 7000)")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  dataset_build_app->add_option("--seed", dataset_build.seed, "seed of every variation")->capture_default_str();
  dataset_build_app->add_option("--frame-rate", dataset_build.frame_rate_hz, "camera frames (= samples) per second")
      ->check(CLI::Range(0.1, 30.0))
      ->capture_default_str();
  dataset_build_app->add_option("--enhanced-fraction", dataset_build.enhanced_fraction,
                                "background-changed frames of enhanced_svr, as a fraction of --samples")
      ->check(CLI::Range(0.0, 0.0499))
      ->capture_default_str();
  dataset_build_app->add_option("--pose-error-position", dataset_build.pose_error_position_m,
                                "std of the twin's position error, m (colocation and latency stand-in)")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  dataset_build_app->add_option("--pose-error-yaw", dataset_build.pose_error_yaw_deg, "std of its yaw error, deg")
      ->check(CLI::Range(0.0, 90.0))
      ->capture_default_str();
  dataset_build_app->add_flag("!--no-steering-noise", dataset_build.steering_noise,
                              "drive without CIL's steering perturbations");
  dataset_build_app->add_flag("!--no-stop-and-go", dataset_build.stop_and_go,
                              "drive without the stops that teach starting from standstill");
  dataset_build_app->add_flag("--expert-obeys-lights", dataset_build.expert_obeys_lights,
                              "the expert stops for red lights (off: a near-side light is out of the camera's view "
                              "at the stop line)");

  svr::cli::DatasetSynthesizeCommand dataset_synthesize;
  CLI::App* dataset_synthesize_app = dataset->add_subcommand(
      "synthesize", "real, virtual, no_registration and svr datasets offline from one recorded bag");
  dataset_synthesize_app->add_option("bag", dataset_synthesize.bag, "bag folder or .db3 file")->required();
  dataset_synthesize_app->add_option("output", dataset_synthesize.output, "folder of the datasets (new, or empty)")
      ->required();
  dataset_synthesize_app->add_option("--variants", dataset_synthesize.variants, "variants to write (default all four)")
      ->delimiter(',');
  dataset_synthesize_app->add_option("--config", dataset_synthesize.synthesis_config,
                                     "the synthesis service's config (camera, pairing, objects; \"\" = defaults)")
      ->capture_default_str();
  dataset_synthesize_app->add_option("--max-age", dataset_synthesize.max_age_s,
                                     "leave out a frame whose drive command, speed or pose is older than this (s)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();

  CLI::App* bag = app.add_subcommand("bag", "rosbag2 bags");
  bag->require_subcommand(1);
  std::string bag_path;
  CLI::App* bag_info = bag->add_subcommand("info", "duration, topics, types, counts, rates, size");
  bag_info->add_option("bag", bag_path, "bag folder or .db3 file")->required()->check(CLI::ExistingPath);
  CLI::App* bag_reindex = bag->add_subcommand("reindex", "rebuild metadata.yaml from the .db3 files");
  bag_reindex->add_option("bag", bag_path, "bag folder")->required()->check(CLI::ExistingDirectory);

  std::string filter_output;
  std::optional<double> filter_start, filter_end;
  std::vector<std::string> filter_topics;
  CLI::App* bag_filter = bag->add_subcommand("filter", "copy a time range and/or topics into a new bag");
  bag_filter->add_option("bag", bag_path, "bag folder or .db3 file")->required()->check(CLI::ExistingPath);
  bag_filter->add_option("output", filter_output, "new bag folder")->required();
  // Bag times are int64 nanoseconds: 1e9 s (31 years) keeps every conversion exact and in range.
  svr::FiniteIn(bag_filter->add_option("--start", filter_start, "seconds from the bag's start (inclusive)"), 0, 1e9);
  svr::FiniteIn(bag_filter->add_option("--end", filter_end, "seconds from the bag's start (exclusive)"), 0, 1e9);
  bag_filter->add_option("--topics", filter_topics, "only these topics");

  svr::cli::BagPlayCommand play;
  CLI::App* bag_play = bag->add_subcommand("play", "republish with the recorded timing");
  bag_play->add_option("bag", play.path, "bag folder or .db3 file")->required()->check(CLI::ExistingPath);
  svr::FiniteIn(bag_play->add_option("-r,--rate", play.rate, "speed factor (default 1)"), 1e-3, 1e3);
  svr::FiniteIn(bag_play->add_option("--start-offset", play.start_offset_s, "skip this many seconds of the bag"), 0, 1e9);
  bag_play->add_flag("-l,--loop", play.loop, "start over at the end");
  bag_play->add_option("--topics", play.topics, "only these topics");
  bag_play->add_option("--remap", play.remaps, "FROM:=TO topic renames");
  bag_play->add_flag("--clock", play.clock, "publish /clock with the bag's time");
  bag_play->add_option("--realtime-priority", play.realtime_priority,
                       "run the player's threads SCHED_FIFO at this priority where permitted (1-99; needs "
                       "root, CAP_SYS_NICE or RLIMIT_RTPRIO, else the normal scheduler with a notice; "
                       "0: the normal scheduler)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  svr::FiniteIn(bag_play->add_option("--wait-for-subscribers", play.wait_for_subscribers_s,
                                     "wait up to this many seconds for a reader on every topic"),
                0, 3600);

  svr::cli::BagExportCommand export_command;
  CLI::App* bag_export = bag->add_subcommand("export", "training dataset for the CIL policy: PNG images + index.csv");
  bag_export->add_option("bag", export_command.bag, "bag folder or .db3 file")->required();
  bag_export->add_option("output", export_command.output, "dataset folder (new, or empty)")->required();
  bag_export->add_option("--image-topic", export_command.image_topic,
                         "image topic (default /svr/ar/camera/image if recorded, else /svr/real/camera/image)");
  bag_export->add_option("--size", export_command.size, "resize images to WxH pixels, e.g. 200x88 as CIL");
  bag_export->add_option("--max-age", export_command.max_age_s,
                         "skip a frame whose drive command, speed or pose is older than this (s, default 0.2)")
      ->check(CLI::PositiveNumber);
  svr::FiniteIn(bag_export->add_option("--start", export_command.start_s, "seconds from the bag's start (inclusive)"),
                0, 1e9);
  svr::FiniteIn(bag_export->add_option("--end", export_command.end_s, "seconds from the bag's start (exclusive)"), 0,
                1e9);

  svr::cli::PlotTrajectoryCommand plot;
  CLI::App* bag_plot = bag->add_subcommand("plot-trajectory",
                                           "top-down PNG: the world, the robot's true path, the twin's, the agents'");
  bag_plot->add_option("bag", plot.bag, "bag folder or .db3 file")->required();
  bag_plot->add_option("--world", plot.world, "the virtual world file of the run (deploy/worlds/...)")->required();
  bag_plot->add_option("--out", plot.out, "PNG file to write")->required();
  bag_plot->add_option("--pixels-per-metre", plot.pixels_per_metre, "resolution (default 80)");
  bag_plot->add_option("--margin", plot.margin_m, "metres around the paths (default 1)");

  svr::cli::SynthesisDeviationCommand deviation;
  CLI::App* bag_deviation = bag->add_subcommand(
      "synthesis-deviation", "object deviation (OD) of the AR images vs the ground truth, in a simulated run");
  bag_deviation->add_option("bag", deviation.bag, "bag folder or .db3 file")->required();
  bag_deviation->add_option("--min-object-pixels", deviation.min_object_pixels,
                            "an object counts where the virtual image shows this many of its pixels (default 50)");

  svr::cli::TrainCommand train_command;
  CLI::App* train = app.add_subcommand("train", "train the CIL network on dataset folders (svr bag export); common/cil/README.md");
  train->add_option("--data", train_command.data, "dataset folder (index.csv + images); repeat for several")
      ->required();
  train->add_option("--output", train_command.output, "output folder: checkpoint.pt, model.pt + .json, best_model.pt")
      ->required();
  train->add_option("--config", train_command.config, "YAML with network:, loss:, training: (deploy/config/train.yaml)")
      ->check(CLI::ExistingFile);
  train->add_option("--iterations", train_command.iterations, "optimisation steps (replaces training.iterations/epochs)")
      ->check(CLI::Range(std::int64_t{1}, std::numeric_limits<std::int64_t>::max()));
  train->add_option("--width-multiplier", train_command.width_multiplier, "network widths x this (1 = CIL, 0.25 = reduced)")
      ->check(CLI::Range(1.0 / 512.0, 4.0));
  train->add_option("--seed", train_command.seed, "seed of initialisation, sampling and augmentation")
      ->check(CLI::Range(std::int64_t{0}, std::numeric_limits<std::int64_t>::max()));
  train->add_option("--threads", train_command.threads, "torch threads (1: bit-reproducible)")->check(CLI::Range(1, 256));
  train->add_flag("--resume", train_command.resume, "continue the run in --output from its checkpoint");
  train->add_option("--export-npy", train_command.export_npy, "also write the final weights as .npy into this new folder");

  svr::cli::PlotRunsCommand plot_runs;
  CLI::App* plot_runs_app =
      app.add_subcommand("plot-runs", "closed-loop evaluation runs (svr_bench_policy --trace-dir CSVs) seen from above");
  plot_runs_app->add_option("traces", plot_runs.traces, "trace CSV files")->required();
  plot_runs_app->add_option("--world", plot_runs.world, "the virtual world file the runs drove in")->required();
  plot_runs_app->add_option("--out", plot_runs.out, "PNG file to write")->required();
  plot_runs_app->add_option("--pixels-per-metre", plot_runs.pixels_per_metre, "resolution")->capture_default_str();

  svr::cli::GradCamCommand grad_cam_command;
  CLI::App* cil = app.add_subcommand("cil", "tools on a trained CIL network; common/cil/README.md");
  cil->require_subcommand(1);
  CLI::App* grad_cam = cil->add_subcommand("grad-cam", "Grad-CAM overlay: where in the camera image an output's evidence lies");
  grad_cam->add_option("--model", grad_cam_command.model, "model.pt (with model.pt.json)")->required();
  grad_cam->add_option("--image", grad_cam_command.image, "320 x 240 camera image (PNG)")->required();
  grad_cam->add_option("--speed", grad_cam_command.speed_mps, "measured speed, m/s")->capture_default_str();
  grad_cam->add_option("--command", grad_cam_command.command, "the branch")
      ->check(CLI::IsMember(svr::cli::GradCamCommandNames()))
      ->capture_default_str();
  grad_cam->add_option("--target", grad_cam_command.target, "the output: brake, throttle or steer (|steer|)")
      ->check(CLI::IsMember({"brake", "throttle", "steer"}))
      ->capture_default_str();
  grad_cam->add_option("--layer", grad_cam_command.layer, "convolution 1..8 (conv1..conv8)")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  grad_cam->add_option("--out", grad_cam_command.out, "PNG to write: the map in JET over the image")->required();

  svr::cli::EvaluateCommand evaluate_command;
  CLI::App* evaluate = cil->add_subcommand("evaluate", "the network against dataset labels: per command and at standstill");
  evaluate->add_option("--model", evaluate_command.model, "model.pt (with model.pt.json)")->required();
  evaluate->add_option("datasets", evaluate_command.datasets, "dataset folders (index.csv + images/)")->required();

  CLI::App* docs = app.add_subcommand("docs", "print generated documentation");
  docs->require_subcommand(1);
  CLI::App* docs_topics = docs->add_subcommand("topics", "the topic table of docs/topics.md");
  std::string parameters_service;
  std::string source_dir = ".";
  CLI::App* docs_parameters =
      docs->add_subcommand("parameters", "the parameter table of services/<service>/README.md");
  docs_parameters->add_option("service", parameters_service, "the service")
      ->required()
      ->check(CLI::IsMember(svr::cli::ParameterServices()));
  docs_parameters->add_option("--source-dir", source_dir,
                              "the source tree whose deploy/config files are read (default: the current folder)")
      ->check(CLI::ExistingDirectory);

  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;
  try {
    // A CLI is quiet by default; --log-level or SVR_LOG_LEVEL make it talk.
    if (log_level.empty() && std::getenv("SVR_LOG_LEVEL") == nullptr) log_level = "warn";
    svr::InitLogging("svr", log_level);
    if (domain) setenv("SVR_DOMAIN_ID", std::to_string(*domain).c_str(), 1);
    graph.discovery_wait = std::chrono::milliseconds(static_cast<long>(wait_s * 1000));
    if (stream.transient_local) stream.reliable = true;
    if (*docs_topics) {
      std::cout << svr::dds::RenderTopicTable();
      return 0;
    }
    if (*docs_parameters) {
      std::cout << svr::cli::RenderServiceParameters(parameters_service, source_dir);
      return 0;
    }
    if (*dataset_build_app) return svr::cli::DatasetBuild(dataset_build);
    if (*dataset_synthesize_app) return svr::cli::DatasetSynthesize(dataset_synthesize);
    if (*train) return svr::cli::Train(train_command, shutdown);
    if (*grad_cam) return svr::cli::CilGradCam(grad_cam_command);
    if (*evaluate) return svr::cli::CilEvaluate(evaluate_command);
    if (*plot_runs_app) return svr::cli::PlotRuns(plot_runs);
    if (*bag_info) return svr::cli::BagInfo(bag_path);
    if (*bag_reindex) return svr::cli::BagReindex(bag_path);
    if (*bag_play) return svr::cli::BagPlay(play, shutdown);
    if (*bag_export) return svr::cli::BagExport(export_command);
    if (*bag_plot) return svr::cli::BagPlotTrajectory(plot);
    if (*bag_deviation) return svr::cli::BagSynthesisDeviation(deviation);
    if (*bag_filter) return svr::cli::BagFilter(bag_path, filter_output, filter_start, filter_end, filter_topics);
    if (*world_render) return svr::cli::WorldRender(render);
    if (*world_scenario) return svr::cli::WorldScenario(scenario);
    if (*list) return svr::cli::TopicList(graph);
    if (*node_list) return svr::cli::NodeList(graph);
    if (*echo) return svr::cli::TopicEcho(stream, shutdown);
    if (*hz) return svr::cli::TopicHz(stream, shutdown);
    if (*bw) return svr::cli::TopicBw(stream, shutdown);
  } catch (const std::exception& error) {
    std::cerr << "svr: " << error.what() << "\n";
    return 1;
  }
  return 2;
}
