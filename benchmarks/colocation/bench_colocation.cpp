// svr_bench_colocation: the paper's experiment 1 (LIS evaluation) on the simulated robot in
// both worlds. For each drive (a shipped scenario driven by the expert from ground truth),
// every method gets the same IMU and 16-beam lidar stream; the table gives the VR matching
// error (the twin's lidar rendered from the method's published pose vs the real scan),
// virtual-pose error against the truth, real-pose ATE, per-scan latency and rates.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <thread>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "svr/base/cli.h"
#include "docs_section.h"
#include "svr/eval/colocation_evaluation.h"

namespace {

using svr::eval::MethodResult;

// The 1-minute load average: latencies on a shared machine mean little without it.
std::string LoadAverage() {
  std::ifstream file("/proc/loadavg");
  std::string one;
  file >> one;
  return one.empty() ? "unknown" : one;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

struct Summary {
  std::vector<double> vr, position, heading, wall, ate;
  std::size_t scans = 0;
  double seconds = 0;
};

void Add(Summary& s, const MethodResult& r) {
  s.vr.insert(s.vr.end(), r.vr_error_m.begin(), r.vr_error_m.end());
  for (const auto& e : r.virtual_errors) {
    s.position.push_back(e.position_m);
    s.heading.push_back(e.heading_rad);
  }
  s.wall.insert(s.wall.end(), r.scan_wall_ms.begin(), r.scan_wall_ms.end());
  if (r.real_ate_m && std::isfinite(*r.real_ate_m)) s.ate.push_back(*r.real_ate_m);
  s.scans += r.scans_processed;
  s.seconds += r.seconds;
}

double Rms(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

std::string Cell(double v, int precision, double scale = 1) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream out;
  out << std::fixed << std::setprecision(precision) << v * scale;
  return out.str();
}

std::string Row(const std::string& name, const Summary& s) {
  std::ostringstream row;
  const double rate = s.seconds > 0 ? static_cast<double>(s.scans) / s.seconds : NAN;
  const double sustainable = s.wall.empty() ? NAN : 1000.0 / Mean(s.wall);
  row << "| " << name << " | " << Cell(Mean(s.vr), 2, 100) << " | " << Cell(Percentile(s.vr, 0.95), 2, 100) << " | "
      << Cell(Rms(s.position), 2, 100) << " | " << Cell(Rms(s.heading), 3, 180 / M_PI) << " | "
      << Cell(Mean(s.ate), 2, 100) << " | " << Cell(Percentile(s.wall, 0.5), 2) << " | "
      << Cell(Percentile(s.wall, 0.99), 2) << " | " << Cell(rate, 1) << " | " << Cell(sustainable, 0) << " |";
  return row.str();
}

const char* kHeader =
    "| method | VR matching mean (cm) | VR matching p95 (cm) | virtual position RMSE (cm) | virtual heading RMSE "
    "(deg) | real ATE (cm) | scan latency median (ms) | scan latency p99 (ms) | scans/s processed | sustainable "
    "scans/s (1 / mean latency) |\n|---|---|---|---|---|---|---|---|---|---|";

void Plot(const std::string& path, const std::vector<MethodResult>& results, const std::string& sequence) {
  const int width = 900, height = 420, left = 70, bottom = 50, top = 40, right = 260;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  double t_max = 0, e_max = 0;
  for (const auto& r : results) {
    if (r.sequence != sequence) continue;
    for (const auto& e : r.virtual_errors) {
      t_max = std::max(t_max, e.t_s);
      e_max = std::max(e_max, e.position_m);
    }
  }
  e_max = std::min(std::max(e_max, 0.01), 0.4);
  const auto X = [&](double t) { return left + static_cast<int>((width - left - right) * t / std::max(t_max, 1e-9)); };
  const auto Y = [&](double e) {
    return height - bottom - static_cast<int>((height - bottom - top) * std::min(e, e_max) / e_max);
  };
  cv::line(image, {left, height - bottom}, {width - right, height - bottom}, cv::Scalar(0, 0, 0));
  cv::line(image, {left, height - bottom}, {left, top}, cv::Scalar(0, 0, 0));
  for (int i = 0; i <= 4; ++i) {
    const double e = e_max * i / 4;
    cv::putText(image, Cell(e, 1, 100), {5, Y(e) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0));
  }
  cv::putText(image, "virtual position error (cm) vs time (s), " + sequence, {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0));
  cv::putText(image, "0", {left - 4, height - bottom + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0));
  cv::putText(image, Cell(t_max, 0), {width - right - 10, height - bottom + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(0, 0, 0));
  const cv::Scalar colours[] = {{40, 40, 220}, {0, 160, 255}, {160, 60, 60}, {60, 160, 60}, {140, 140, 140}, {0, 0, 0}};
  constexpr int kColours = sizeof(colours) / sizeof(colours[0]);
  int index = 0;
  for (const auto& r : results) {
    if (r.sequence != sequence) continue;
    const cv::Scalar colour = colours[index % kColours];
    for (std::size_t i = 1; i < r.virtual_errors.size(); ++i) {
      cv::line(image, {X(r.virtual_errors[i - 1].t_s), Y(r.virtual_errors[i - 1].position_m)},
               {X(r.virtual_errors[i].t_s), Y(r.virtual_errors[i].position_m)}, colour, 1, cv::LINE_AA);
    }
    cv::line(image, {width - right + 10, top + 20 * index + 10}, {width - right + 30, top + 20 * index + 10}, colour, 2);
    cv::putText(image, r.method, {width - right + 35, top + 20 * index + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.35,
                cv::Scalar(0, 0, 0));
    ++index;
  }
  if (!cv::imwrite(path, image)) throw std::runtime_error("cannot write " + path);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"svr_bench_colocation: the paper's LIS evaluation (experiment 1) on the simulated robot"};
  std::string docs, plot;
  std::vector<std::string> sequences = {"cut_in",         "car_following",     "red_light",    "turns",
                                        "agx_cut_in", "agx_car_following", "agx_red_light"};
  double seconds = 0, lidar_rate = 50;
  bool exact_twin = false;
  std::vector<std::string> method_filter;
  std::vector<std::string> collision_sequences = {"cut_in", "car_following", "agx_cut_in", "agx_car_following"};
  app.add_option("--write-docs", docs, "rewrite the '## Colocation' section of this markdown file");
  app.add_option("--plot", plot, "write the error-over-time plot of the first sequence (PNG)");
  app.add_option("--sequences", sequences, "scenario names under deploy/scenarios");
  app.add_option("--seconds", seconds, "cap each drive at this many seconds (0: the scenario's duration)");
  app.add_option("--lidar-rate", lidar_rate, "lidar rotation rate, Hz")->check(CLI::Range(1.0, 100.0));
  app.add_flag("--exact-twin", exact_twin,
               "physical worlds without per-object errors (only the calibration offset): the estimator's own error");
  app.add_option("--methods", method_filter,
                 "run only the methods whose name contains one of these (e.g. LIS LIO); the ground-truth reference always runs");
  app.add_option("--collision-sequences", collision_sequences,
                 "scenarios driven blind (the cruise driver) to compare each method's contacts with the truth's; "
                 "none: skip");
  if (const auto code = svr::ParseCommandLine(app, argc, argv)) return *code;
  if (collision_sequences.size() == 1 && collision_sequences.front() == "none") collision_sequences.clear();
  try {
    if (!docs.empty()) svr::bench::CheckDocsWritable(docs);
    std::vector<svr::eval::Method> methods =
        svr::eval::StandardMethods(svr::eval::RobotColocationConfig());
    if (!method_filter.empty()) {
      const auto filtered_out = [&](const svr::eval::Method& m) {
        if (m.name.rfind("reference", 0) == 0) return false;
        return std::none_of(method_filter.begin(), method_filter.end(),
                            [&](const std::string& f) { return m.name.find(f) != std::string::npos; });
      };
      methods.erase(std::remove_if(methods.begin(), methods.end(), filtered_out), methods.end());
    }
    const auto make_spec = [&](const std::string& name) {
      svr::eval::SequenceSpec spec;
      spec.name = name;
      spec.scenario_path = std::string(SVR_SOURCE_DIR) + "/deploy/scenarios/" + name + ".yaml";
      spec.duration_s = seconds;
      spec.lidar_rate_hz = lidar_rate;
      spec.as_built = !exact_twin;
      return spec;
    };
    const std::string load_at_start = LoadAverage();
    std::vector<MethodResult> all;
    for (const std::string& name : sequences) {
      const svr::eval::SequenceSpec spec = make_spec(name);
      std::fprintf(stderr, "[colocation] %s ...\n", name.c_str());
      const auto results = svr::eval::RunSequence(spec, methods, [](const std::string& line) {
        std::fprintf(stderr, "[colocation]   %s\n", line.c_str());
      });
      for (const auto& r : results) {
        std::fprintf(stderr, "[colocation]   %-34s VR %.2f cm  pos RMSE %.2f cm  status %s\n", r.method.c_str(),
                     100 * Mean(r.vr_error_m), 100 * [&] {
                       std::vector<double> p;
                       for (const auto& e : r.virtual_errors) p.push_back(e.position_m);
                       return Rms(p);
                     }(),
                     r.final_status.c_str());
      }
      all.insert(all.end(), results.begin(), results.end());
    }
    std::map<std::string, Summary> per_method;
    std::vector<std::string> order;
    for (const auto& r : all) {
      if (!per_method.count(r.method)) order.push_back(r.method);
      Add(per_method[r.method], r);
    }
    std::ostringstream table;
    table << kHeader << "\n";
    for (const std::string& m : order) table << Row(m, per_method[m]) << "\n";
    std::ostringstream per_sequence;
    per_sequence << "| sequence | method | VR matching mean (cm) | virtual position RMSE (cm) | virtual heading RMSE (deg) | "
                    "final status |\n|---|---|---|---|---|---|\n";
    for (const auto& r : all) {
      Summary s;
      Add(s, r);
      per_sequence << "| " << r.sequence << " | " << r.method << " | " << Cell(Mean(s.vr), 2, 100) << " | "
                   << Cell(Rms(s.position), 2, 100) << " | " << Cell(Rms(s.heading), 3, 180 / M_PI) << " | "
                   << r.final_status << " |\n";
    }
    // Collisions: the blind driver hits the scenario's agents; each method's twin should meet
    // them where and when the truth's does (the virtual world's collision test on its pose).
    std::ostringstream contacts;
    if (!collision_sequences.empty()) {
      contacts << "| sequence | method | truth contacts | matched (same agent, within 0.1 s) | missed | spurious | "
                  "max time error (s) |\n|---|---|---|---|---|---|---|\n";
      for (const std::string& name : collision_sequences) {
        svr::eval::SequenceSpec spec = make_spec(name);
        spec.driver = "cruise";
        std::fprintf(stderr, "[colocation] %s, blind driver ...\n", name.c_str());
        const auto results = svr::eval::RunSequence(spec, methods);
        const auto truth = std::find_if(results.begin(), results.end(),
                                        [](const auto& r) { return r.method.rfind("reference", 0) == 0; });
        if (truth == results.end()) throw std::runtime_error("the ground-truth reference did not run");
        for (const auto& r : results) {
          if (&r == &*truth) continue;
          const auto c = svr::eval::CompareContacts(truth->contacts, r.contacts, 0.1);
          contacts << "| " << name << " | " << r.method << " | " << c.truth << " | " << c.matched << " | " << c.missed
                   << " | " << c.spurious << " | " << (c.matched > 0 ? Cell(c.max_time_error_s, 2, 1) : "-") << " |\n";
        }
      }
    }
    const std::string machine = "Machine: " + std::to_string(std::thread::hardware_concurrency()) +
                                " cores, 1-minute load average " + load_at_start + " at the start and " + LoadAverage() +
                                " at the end (other work on the machine inflates the latencies).";
    std::cout << "\nAll sequences (" << sequences.size() << "), lidar " << lidar_rate << " Hz. " << machine << "\n"
              << table.str()
              << "\nPer sequence:\n" << per_sequence.str() << "\nCollisions (blind driver):\n" << contacts.str();
    if (!plot.empty()) Plot(plot, all, sequences.front());
    if (!docs.empty()) {
      std::ostringstream section;
      section << (exact_twin ? "## Colocation (exact twin)\n\n" : "## Colocation\n\n")
              << "Command: `" << svr::bench::CommandLine(argc, argv) << "`\n\n"
              << "The paper's experiment 1 on the simulated robot: each drive is a shipped scenario driven by the "
                 "expert from ground truth after 1 s at rest; every method gets the same IMU (200 Hz, consumer MEMS "
                 "noise) and 16-beam lidar (" << lidar_rate << " Hz, 720 columns, 1.5 cm range noise) stream. "
                 "Colocation starts from the twin's lane start, so its calibration error is the worlds' offset "
                 "(0.3 m, 2 deg). VR matching error: the twin's noise-free lidar rendered from the pose each method "
                 "had published at each column's time, its points' distance to planes fitted to the real scan "
                 "(sampled every 0.1 s). Virtual position/heading: the published pose (held between publications) "
                 "against the truth at 100 Hz. Real ATE: the odometry-frame trajectory after a rigid alignment. "
                 "Latency: wall time per processed scan on one core. " << machine << "\n\n"
              << table.str() << "\n" << per_sequence.str();
      if (!collision_sequences.empty()) {
        section << "\nCollisions: the same sequences driven by the cruise driver, blind to the agents, so the scenario's "
                   "agents hit the robot. The twin's footprint at each method's published pose is tested against "
                   "the agents' (as the virtual world does) at every policy step (20 Hz, so times are multiples of "
                   "0.05 s); a contact is the first overlap with an agent. *Truth "
                   "contacts* are those of the ground-truth twin (100 Hz); a method's contact *matches* one when it "
                   "is with the same agent within 0.1 s.\n\n"
                << contacts.str();
      }
      if (!plot.empty()) section << "\n![virtual position error over time](" << plot.substr(plot.find("docs/") == std::string::npos ? 0 : plot.find("docs/") + 5) << ")\n";
      svr::bench::WriteDocsSection(docs, section.str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "svr_bench_colocation: %s\n", e.what());
    return 1;
  }
  return 0;
}
