#include "svr/dds/dynamic_printer.h"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

#include <algorithm>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <string>

#include <fastrtps/types/DynamicType.h>
#include <fastrtps/types/DynamicTypeMember.h>
#include <fastrtps/types/MemberDescriptor.h>
#include <fastrtps/types/TypeDescriptor.h>

namespace svr::dds {

namespace types = eprosima::fastrtps::types;
namespace cdr = eprosima::fastcdr;

namespace {

constexpr std::size_t kEncapsulationBytes = 4;

bool IsPrimitive(types::TypeKind kind) {
  switch (kind) {
    case types::TK_BOOLEAN: case types::TK_BYTE: case types::TK_INT16: case types::TK_INT32:
    case types::TK_INT64: case types::TK_UINT16: case types::TK_UINT32: case types::TK_UINT64:
    case types::TK_FLOAT32: case types::TK_FLOAT64: case types::TK_CHAR8: case types::TK_STRING8:
    case types::TK_ENUM:
      return true;
    default:
      return false;
  }
}

std::string KindName(types::TypeKind kind) {
  switch (kind) {
    case types::TK_BOOLEAN: return "bool";
    case types::TK_BYTE: return "uint8";
    case types::TK_INT16: return "int16";
    case types::TK_INT32: return "int32";
    case types::TK_INT64: return "int64";
    case types::TK_UINT16: return "uint16";
    case types::TK_UINT32: return "uint32";
    case types::TK_UINT64: return "uint64";
    case types::TK_FLOAT32: return "float32";
    case types::TK_FLOAT64: return "float64";
    case types::TK_CHAR8: return "char";
    case types::TK_STRING8: return "string";
    case types::TK_ENUM: return "enum";
    case types::TK_STRUCTURE: return "struct";
    default: return "kind 0x" + [&] {
      std::ostringstream hex;
      hex << std::hex << static_cast<int>(kind);
      return hex.str();
    }();
  }
}

std::string FormatDouble(double value) {
  std::ostringstream text;
  text << std::setprecision(std::numeric_limits<double>::max_digits10 - 2) << value;
  std::string s = text.str();
  // Keep floats recognisable as floats, as ROS 2 does ("1.0", not "1").
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string FormatFloat(float value) {
  std::ostringstream text;
  text << std::setprecision(std::numeric_limits<float>::digits10) << value;
  std::string s = text.str();
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string Quote(const std::string& text) {
  if (!text.empty() && text.find_first_of(":#'\"\n[]{},&*!|>%@`") == std::string::npos && text.front() != ' ' &&
      text.back() != ' ') {
    return text;
  }
  std::string quoted = "'";
  for (char c : text) quoted += (c == '\'') ? std::string("''") : std::string(1, c);
  return quoted + "'";
}

class CdrPrinter {
 public:
  CdrPrinter(cdr::Cdr& in, std::ostream& out, const PrintOptions& options) : in_(in), out_(out), options_(options) {}

  void Struct(const types::DynamicType_ptr& type, int indent) {
    std::map<types::MemberId, types::DynamicTypeMember*> members;
    type->get_all_members(members);
    for (const auto& [id, member] : members) {
      Field(member->get_name(), member->get_descriptor()->get_type(), indent);
    }
  }

 private:
  template <class T>
  T Read() {
    T value{};
    in_ >> value;
    return value;
  }

  std::string Primitive(types::TypeKind kind) {
    switch (kind) {
      case types::TK_BOOLEAN: return Read<bool>() ? "true" : "false";
      case types::TK_BYTE: return std::to_string(static_cast<unsigned>(Read<std::uint8_t>()));
      case types::TK_INT16: return std::to_string(Read<std::int16_t>());
      case types::TK_INT32: return std::to_string(Read<std::int32_t>());
      case types::TK_INT64: return std::to_string(Read<std::int64_t>());
      case types::TK_UINT16: return std::to_string(Read<std::uint16_t>());
      case types::TK_UINT32: return std::to_string(Read<std::uint32_t>());
      case types::TK_ENUM: return std::to_string(Read<std::uint32_t>());
      case types::TK_UINT64: return std::to_string(Read<std::uint64_t>());
      case types::TK_FLOAT32: return FormatFloat(Read<float>());
      case types::TK_FLOAT64: return FormatDouble(Read<double>());
      case types::TK_CHAR8: return Quote(std::string(1, Read<char>()));
      case types::TK_STRING8: return Quote(Read<std::string>());
      default: throw DecodeError("cannot decode " + KindName(kind));
    }
  }

  /// Consumes @p count elements of a primitive kind without formatting them.
  void Skip(types::TypeKind kind, std::size_t count) {
    std::size_t size = 0;
    switch (kind) {
      case types::TK_BOOLEAN: case types::TK_BYTE: case types::TK_CHAR8: size = 1; break;
      case types::TK_INT16: case types::TK_UINT16: size = 2; break;
      case types::TK_INT32: case types::TK_UINT32: case types::TK_FLOAT32: case types::TK_ENUM: size = 4; break;
      case types::TK_INT64: case types::TK_UINT64: case types::TK_FLOAT64: size = 8; break;
      default:
        for (std::size_t i = 0; i < count; ++i) Primitive(kind);
        return;
    }
    if (count == 0) return;
    Primitive(kind);  // aligns to the element size; the rest are contiguous
    if (!in_.jump((count - 1) * size)) throw DecodeError("payload ends inside a " + KindName(kind) + " array");
  }

  void Field(const std::string& name, const types::DynamicType_ptr& type, int indent) {
    const std::string pad(static_cast<std::size_t>(indent) * 2, ' ');
    const types::TypeKind kind = type->get_kind();
    if (IsPrimitive(kind)) {
      out_ << pad << name << ": " << Primitive(kind) << "\n";
    } else if (kind == types::TK_STRUCTURE) {
      out_ << pad << name << ":\n";
      Struct(type, indent + 1);
    } else if (kind == types::TK_SEQUENCE || kind == types::TK_ARRAY) {
      const std::size_t count = kind == types::TK_ARRAY ? type->get_total_bounds() : Read<std::uint32_t>();
      Elements(name, type->get_descriptor()->get_element_type(), count, indent);
    } else if (kind == types::TK_ALIAS) {
      Field(name, type->get_descriptor()->get_base_type(), indent);
    } else {
      throw DecodeError("field '" + name + "' has a " + KindName(kind) + " type, which svr cannot decode");
    }
  }

  void Elements(const std::string& name, types::DynamicType_ptr element_type, std::size_t count, int indent) {
    const std::string pad(static_cast<std::size_t>(indent) * 2, ' ');
    while (element_type->get_kind() == types::TK_ALIAS) element_type = element_type->get_descriptor()->get_base_type();
    const types::TypeKind element_kind = element_type->get_kind();
    if (IsPrimitive(element_kind)) {
      const bool summarise = count > options_.max_elements;
      const std::size_t shown = summarise ? std::min(count, options_.summary_elements) : count;
      out_ << pad << name << ": "
           << (summarise ? "<" + std::to_string(count) + " x " + KindName(element_kind) + ": " : "[");
      for (std::size_t i = 0; i < shown; ++i) out_ << (i > 0 ? ", " : "") << Primitive(element_kind);
      Skip(element_kind, count - shown);
      out_ << (summarise ? ", ...>" : "]") << "\n";
      return;
    }
    if (element_kind != types::TK_STRUCTURE) {
      throw DecodeError("field '" + name + "' holds " + KindName(element_kind) + " elements, which svr cannot decode");
    }
    if (count == 0) {
      out_ << pad << name << ": []\n";
      return;
    }
    out_ << pad << name << ":\n";
    std::ostream* const real_out = &out_;
    std::ostringstream discard;
    for (std::size_t i = 0; i < count; ++i) {
      // Elements past the limit are still decoded (to stay in step) but not shown.
      const bool shown = i < options_.max_elements;
      std::ostringstream element;
      CdrPrinter(in_, shown ? static_cast<std::ostream&>(element) : discard, options_).Struct(element_type, indent + 1);
      if (!shown) continue;
      // The element's first line goes after "- "; the others keep their indentation.
      std::string text = element.str();
      const std::size_t strip = static_cast<std::size_t>(indent + 1) * 2;
      *real_out << pad << "- " << (text.size() >= strip ? text.substr(strip) : text);
    }
    if (count > options_.max_elements) out_ << pad << "- <" << (count - options_.max_elements) << " more>\n";
  }

  cdr::Cdr& in_;
  std::ostream& out_;
  const PrintOptions& options_;
};

}  // namespace

void PrintCdr(const std::vector<std::uint8_t>& serialized, const types::DynamicType_ptr& type, std::ostream& out,
              const PrintOptions& options) {
  if (!type) throw DecodeError("no type to decode with");
  if (serialized.size() < kEncapsulationBytes) {
    throw DecodeError("payload of " + std::to_string(serialized.size()) + " bytes has no CDR encapsulation header");
  }
  // Byte 1 of the encapsulation: 0 = CDR big endian, 1 = CDR little endian (XCDR1, as ROS 2).
  if (serialized[0] != 0 || serialized[1] > 1) {
    throw DecodeError("unsupported CDR encapsulation 0x" + [&] {
      std::ostringstream hex;
      hex << std::hex << std::setfill('0') << std::setw(2) << int(serialized[0]) << std::setw(2) << int(serialized[1]);
      return hex.str();
    }() + " (only plain CDR is decoded)");
  }
  cdr::FastBuffer buffer(reinterpret_cast<char*>(const_cast<std::uint8_t*>(serialized.data())), serialized.size());
  cdr::Cdr in(buffer, cdr::Cdr::DEFAULT_ENDIAN, cdr::Cdr::DDS_CDR);
  std::ostringstream text;
  try {
    in.read_encapsulation();
    CdrPrinter(in, text, options).Struct(type, 0);
  } catch (const cdr::exception::Exception& error) {
    throw DecodeError("payload of " + std::to_string(serialized.size()) + " bytes does not decode as " +
                      type->get_name() + ": " + error.what() + " after " +
                      std::to_string(in.getSerializedDataLength()) + " bytes");
  }
  out << text.str();
}

}  // namespace svr::dds
