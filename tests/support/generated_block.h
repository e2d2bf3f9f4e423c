// The generated part of a document, for tests that keep it equal to the code that generates it.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace svr::testing {

/// The text of file @p path between "<!-- BEGIN GENERATED: <command> -->\n" and the next
/// "<!-- END GENERATED -->". Records a test failure (and returns "") if the file cannot be
/// read or lacks a marker.
inline std::string GeneratedBlock(const std::string& path, const std::string& command) {
  std::ifstream file(path);
  if (!file) {
    ADD_FAILURE() << "cannot read " << path;
    return "";
  }
  std::stringstream text;
  text << file.rdbuf();
  const std::string doc = text.str();
  const std::string begin = "<!-- BEGIN GENERATED: " + command + " -->\n";
  const std::string end = "<!-- END GENERATED -->";
  const std::size_t from = doc.find(begin);
  if (from == std::string::npos) {
    ADD_FAILURE() << path << " lacks the marker " << begin;
    return "";
  }
  const std::size_t to = doc.find(end, from);
  if (to == std::string::npos) {
    ADD_FAILURE() << path << " lacks the marker " << end << " after " << begin;
    return "";
  }
  return doc.substr(from + begin.size(), to - from - begin.size());
}

}  // namespace svr::testing
