#include "svr/base/parameter_docs.h"

#include <map>
#include <set>
#include <stdexcept>

namespace svr {
namespace {

// A markdown table cell: a '|' would end it.
std::string Cell(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '|') {
      out += '\\';
    }
    out += c;
  }
  return out;
}

std::string Code(const std::string& text) { return "`" + Cell(text) + "`"; }

std::string DefaultCell(const ParameterRead& read) {
  if (read.required) {
    return "required";
  }
  // Read without a default only after Has() found it: absent means what the meaning says.
  return read.default_value ? Code(*read.default_value) : "optional";
}

std::string ValuesCell(const ParameterRead& read) {
  if (read.values.empty()) {
    return "—";
  }
  std::string out;
  for (const std::string& value : read.values) {
    out += (out.empty() ? "" : ", ") + Code(value);
  }
  return out;
}

std::string FileList(const std::vector<ParameterFile>& files) {
  std::string out;
  for (const ParameterFile& file : files) {
    out += (out.empty() ? "" : ", ") + file.path;
  }
  return out;
}

// True if `key` was read as a parameter, or is a section some parameter was read under.
bool Reached(const std::string& key, const std::set<std::string>& read_keys) {
  for (const std::string& read : read_keys) {
    if (read == key || read.rfind(key + ".", 0) == 0 || read.rfind(key + "[].", 0) == 0) {
      return true;
    }
  }
  return false;
}

}  // namespace

std::string RenderParameterTables(const ParameterTableSpec& spec, const std::string& source_dir) {
  const std::string context = "svr docs parameters " + spec.service + ": ";
  if (spec.files.empty()) {
    throw std::runtime_error(context + "no configuration file to read");
  }
  std::map<std::string, std::size_t> doc_index;  // key -> position in spec.docs
  for (std::size_t i = 0; i < spec.docs.size(); ++i) {
    const ParameterDoc& doc = spec.docs[i];
    if (doc.meaning.empty()) {
      throw std::runtime_error(context + "the description of '" + doc.key + "' is empty");
    }
    if (!doc_index.emplace(doc.key, i).second) {
      throw std::runtime_error(context + "'" + doc.key + "' is described twice");
    }
  }

  std::set<std::string> read_keys;  // over all files
  std::vector<std::string> absent_lookups;
  std::string out;
  for (std::size_t i = 0; i < spec.files.size(); ++i) {
    const ParameterFile& file = spec.files[i];
    ConfigNode root = ConfigNode::LoadFile(source_dir + "/" + file.path);
    root.RecordReads();
    spec.read(root);
    // The rows in the order of the descriptions: an author's order, where the order of reads
    // would depend on how a compiler sequences the arguments of one call.
    std::map<std::size_t, ParameterRead> new_reads;
    for (const ParameterRead& read : root.Reads()) {
      if (!read_keys.insert(read.key).second) {
        continue;  // an earlier file's table has it
      }
      const auto doc = doc_index.find(read.key);
      if (doc == doc_index.end()) {
        throw std::runtime_error(context + "'" + read.key + "' is read by the code (from " + file.path +
                                 ") but has no description");
      }
      new_reads.emplace(doc->second, read);
    }
    if (new_reads.empty()) {
      throw std::runtime_error(context + file.path + " reaches no key that the files before it do not");
    }
    for (const std::string& key : root.AbsentLookups()) absent_lookups.push_back(key);
    if (i == 0) {
      out += "Read from `" + file.path + "` (— in the shipped value: the file leaves the key out):\n\n";
    } else {
      out += "\nRead only " + file.reaches + " (from `" + file.path + "`):\n\n";
    }
    out += "| key | type | default | range | shipped value | meaning |\n|---|---|---|---|---|---|\n";
    for (const auto& [position, read] : new_reads) {
      out += "| " + Code(read.key) + " | " + read.type + " | " + DefaultCell(read) + " | " +
             (read.range ? *read.range : "") + " | " + ValuesCell(read) + " | " + Cell(spec.docs[position].meaning) +
             " |\n";
    }
  }

  for (const ParameterDoc& doc : spec.docs) {
    if (read_keys.count(doc.key) == 0) {
      throw std::runtime_error(context + "the description of '" + doc.key + "' names a key that no read of " +
                               FileList(spec.files) + " produced");
    }
  }
  std::string unreached;
  std::set<std::string> listed;
  for (const std::string& key : absent_lookups) {
    if (!Reached(key, read_keys) && listed.insert(key).second) {
      unreached += (unreached.empty() ? "" : ", ") + Code(key);
    }
  }
  if (!unreached.empty()) {
    out += "\nLooked up by the code but in none of these files, so not shown: " + unreached + ".\n";
  }
  return out;
}

}  // namespace svr
