#include "docs_section.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace svr::bench {

void WriteDocsSection(const std::string& path, const std::string& section) {
  std::vector<std::string> lines;
  bool exists = false;
  {
    std::ifstream in(path);
    if (in) {
      exists = true;
      std::string line;
      while (std::getline(in, line)) lines.push_back(line);
      if (in.bad()) throw std::runtime_error("cannot read " + path);
    }
  }
  std::vector<std::string> section_lines;
  {
    std::istringstream in(section);
    std::string line;
    while (std::getline(in, line)) section_lines.push_back(line);
  }
  if (!exists) {
    lines = {"# Benchmarks",
             "",
             "Every table here is printed by a program, which also rewrites its own section; the command is "
             "given with each table.",
             ""};
  }
  const auto is_heading2 = [](const std::string& line) { return line.rfind("## ", 0) == 0; };
  const std::string heading = section_lines.empty() ? std::string() : section_lines.front();
  if (heading.rfind("## ", 0) != 0) throw std::invalid_argument("a docs section must start with a '## ' heading");
  const auto begin = std::find(lines.begin(), lines.end(), heading);
  if (begin == lines.end()) {
    if (!lines.empty() && !lines.back().empty()) lines.emplace_back();
    lines.insert(lines.end(), section_lines.begin(), section_lines.end());
  } else {
    auto end = std::find_if(std::next(begin), lines.end(), is_heading2);
    std::vector<std::string> replacement = section_lines;
    if (end != lines.end()) replacement.emplace_back();  // blank line before the next section
    const auto at = lines.erase(begin, end);
    lines.insert(at, replacement.begin(), replacement.end());
  }
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + temporary);
    for (const auto& line : lines) out << line << "\n";
    if (!out) throw std::runtime_error("cannot write " + temporary);
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    throw std::runtime_error("cannot replace " + path);
  }
}

void CheckDocsWritable(const std::string& path) {
  const std::string temporary = path + ".tmp";
  std::ofstream out(temporary, std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write " + temporary + " (for --write-docs " + path + ")");
  out.close();
  std::remove(temporary.c_str());
}

namespace {

std::string ShellQuote(const std::string& arg) {
  const bool plain = !arg.empty() && arg.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                                           "0123456789_./=:,+-") == std::string::npos;
  if (plain) return arg;
  std::string quoted = "'";
  for (const char c : arg) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

}  // namespace

std::string CommandLine(int argc, char** argv) {
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i == 0 ? "" : " ") + ShellQuote(argv[i]);
  return command;
}

}  // namespace svr::bench
