#pragma once

// Shared by the trainer's tests: a tiny dataset folder written as `svr bag export` writes one
// (320 x 240 PNGs + index.csv with a header row + dataset.yaml), no committed data.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "svr/cil/input.h"

namespace svr::cil::test {

/// One row of the tiny dataset; image_file is images/<frame>.png unless set.
struct Row {
  double steer = 0;
  double throttle = 0.5;
  double brake = 0;
  int command = 0;  ///< the dataset's 0..3
  double speed_mps = 0.5;
  std::string image_file;  ///< "" = images/<frame 000000>.png
};

/// The exporter's column subset the trainer reads plus columns it must ignore, not in the
/// exporter's order: the trainer reads by header name.
inline const std::vector<std::string>& TinyColumns() {
  static const std::vector<std::string> columns = {"frame", "command", "image_file", "speed_mps", "brake",
                                                   "steer", "scenario", "throttle", "command_name"};
  return columns;
}

/// A 320 x 240 BGR image (as cv::imwrite takes it) whose content depends on @p frame: a
/// gradient and a block whose place moves, so augmentations and the crop have texture.
inline cv::Mat TinyImage(int frame) {
  cv::Mat bgr(kCameraHeight, kCameraWidth, CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<unsigned char>((x + frame * 7) % 256),
                                          static_cast<unsigned char>(y % 256), static_cast<unsigned char>(60 + frame % 100));
    }
  }
  bgr(cv::Rect((frame * 13) % 280, 100, 40, 40)).setTo(cv::Scalar(250, 250, 250));
  return bgr;
}

/// Writes @p rows as a dataset into @p folder (created); images for rows whose image_file is
/// empty. @p columns overrides the header (a missing column, ...).
inline void WriteDataset(const std::string& folder, const std::vector<Row>& rows,
                         const std::vector<std::string>& columns = TinyColumns()) {
  std::filesystem::create_directories(std::filesystem::path(folder) / "images");
  std::ofstream index(std::filesystem::path(folder) / "index.csv");
  for (std::size_t i = 0; i < columns.size(); ++i) index << (i ? "," : "") << columns[i];
  index << "\n";
  for (std::size_t frame = 0; frame < rows.size(); ++frame) {
    const Row& row = rows[frame];
    char name[32];
    std::snprintf(name, sizeof name, "images/%06zu.png", frame);
    const std::string image_file = row.image_file.empty() ? name : row.image_file;
    if (row.image_file.empty()) {
      cv::imwrite((std::filesystem::path(folder) / image_file).string(), TinyImage(static_cast<int>(frame)));
    }
    for (std::size_t i = 0; i < columns.size(); ++i) {
      const std::string& c = columns[i];
      index << (i ? "," : "");
      if (c == "frame") index << frame;
      if (c == "command") index << row.command;
      if (c == "image_file") index << image_file;
      if (c == "speed_mps") index << row.speed_mps;
      if (c == "brake") index << row.brake;
      if (c == "steer") index << row.steer;
      if (c == "scenario") index << "\"cut_in, variant a\"";  // quoted comma: must not shift columns
      if (c == "throttle") index << row.throttle;
      if (c == "command_name") index << "x";
    }
    index << "\n";
  }
  std::ofstream(std::filesystem::path(folder) / "dataset.yaml") << "frames_written: " << rows.size() << "\n";
}

/// @p count rows cycling through the commands of @p commands (0..3), with steer, throttle
/// and speed varying by frame.
inline std::vector<Row> TinyRows(int count, const std::vector<int>& commands = {0, 1, 2, 3}) {
  std::vector<Row> rows;
  for (int i = 0; i < count; ++i) {
    Row row;
    row.command = commands[static_cast<std::size_t>(i) % commands.size()];
    row.steer = 0.1 * (i % 11) - 0.5;
    row.throttle = 0.05 * (i % 20);
    row.brake = i % 7 == 0 ? 1.0 : 0.0;
    row.speed_mps = 0.04 * (i % 25);
    rows.push_back(row);
  }
  return rows;
}

}  // namespace svr::cil::test
