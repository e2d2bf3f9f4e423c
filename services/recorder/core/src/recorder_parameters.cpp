#include "svr/recorder/recorder_parameters.h"

#include "svr/recorder/recorder_config.h"

namespace svr::recorder {
namespace {

const std::vector<ParameterDoc> kDocs = {
    {"recorder.output", "bag folder to create (it must not exist); -o overrides it"},
    {"recorder.all", "record every topic on the domain; -a sets it"},
    {"recorder.topics", "exact ROS 2 topic names to record; names on the command line replace them"},
    {"recorder.regex", "record the topics whose name this ECMAScript regex finds; \"\" = none; -e overrides it"},
    {"recorder.exclude_regex", "then leave out the topics whose name this regex finds; \"\" = none; -x overrides it"},
    {"recorder.include_hidden", "also ros_discovery_info and DDS topics without a ROS 2 name"},
    {"recorder.discovery_period_ms", "how often new topics are looked for, ms"},
    {"recorder.flush_interval_ms", "one transaction per interval: a crash loses at most this much, ms"},
    {"recorder.queue_capacity_messages", "messages waiting for the writer beyond which new ones are dropped"},
    {"recorder.queue_capacity_mb", "... or bytes waiting, MiB"},
    {"recorder.max_file_mb", "split the bag into files of this size; 0 = never, MiB"},
    {"recorder.max_file_duration_s", "or of this time span; 0 = never, s"},
};

}  // namespace

const std::vector<ParameterDoc>& RecorderParameterDocs() { return kDocs; }

ParameterTableSpec RecorderParameterTable() {
  return {"recorder",
          {{"deploy/config/recorder.yaml", ""}},
          [](const ConfigNode& root) { RecorderConfig::FromConfig(root); },
          kDocs};
}

}  // namespace svr::recorder
