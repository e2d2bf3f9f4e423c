#include "svr/sim/obj_reader.h"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace svr::sim {
namespace {

[[noreturn]] void Fail(const std::string& origin, int line, const std::string& what) {
  throw std::runtime_error(origin + ":" + std::to_string(line) + ": " + what);
}

double ParseNumber(const std::string& token, const std::string& origin, int line) {
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(token.c_str(), &end);
  if (end == token.c_str() || *end != '\0' || errno == ERANGE) {
    Fail(origin, line, "'" + token + "' is not a number");
  }
  return value;
}

// The vertex index of a face token "i", "i/t", "i//n" or "i/t/n" (1-based or negative).
int ParseFaceIndex(const std::string& token, std::size_t vertex_count, const std::string& origin,
                   int line) {
  const std::string index_text = token.substr(0, token.find('/'));
  errno = 0;
  char* end = nullptr;
  const long index = std::strtol(index_text.c_str(), &end, 10);
  if (index_text.empty() || *end != '\0' || errno == ERANGE) {
    Fail(origin, line, "face vertex '" + token + "' is not an index");
  }
  const long count = static_cast<long>(vertex_count);
  const long resolved = index > 0 ? index - 1 : count + index;
  if (index == 0 || resolved < 0 || resolved >= count) {
    Fail(origin, line,
         "face vertex index " + std::to_string(index) + " is out of range (" +
             std::to_string(vertex_count) + " vertices defined so far)");
  }
  return static_cast<int>(resolved);
}

}  // namespace

TriangleMesh ParseObj(const std::string& text, const std::string& origin) {
  TriangleMesh mesh;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  std::vector<int> face;
  while (std::getline(in, raw)) {
    ++line;
    if (const auto hash = raw.find('#'); hash != std::string::npos) raw.resize(hash);
    std::istringstream fields(raw);
    std::string keyword;
    if (!(fields >> keyword)) continue;  // blank or comment
    if (keyword == "v") {
      std::vector<std::string> tokens;
      for (std::string token; fields >> token;) tokens.push_back(token);
      if (tokens.size() != 3 && tokens.size() != 4) {
        Fail(origin, line,
             "a vertex needs 3 coordinates (optionally w), got " + std::to_string(tokens.size()));
      }
      mesh.vertices.emplace_back(ParseNumber(tokens[0], origin, line),
                                 ParseNumber(tokens[1], origin, line),
                                 ParseNumber(tokens[2], origin, line));
    } else if (keyword == "f") {
      face.clear();
      for (std::string token; fields >> token;) {
        face.push_back(ParseFaceIndex(token, mesh.vertices.size(), origin, line));
      }
      if (face.size() < 3) {
        Fail(origin, line, "a face needs at least 3 vertices, got " + std::to_string(face.size()));
      }
      for (std::size_t i = 1; i + 1 < face.size(); ++i) {
        mesh.triangles.emplace_back(face[0], face[i], face[i + 1]);
      }
    }
    // Everything else (vt, vn, o, g, s, usemtl, mtllib, l, p, ...) carries nothing we render.
  }
  return mesh;
}

TriangleMesh ReadObj(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open OBJ file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path + ": cannot read OBJ file");
  return ParseObj(text.str(), path);
}

}  // namespace svr::sim
