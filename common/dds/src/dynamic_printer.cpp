#include "svr/dds/dynamic_printer.h"

#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <string>

#include <fastrtps/types/DynamicData.h>
#include <fastrtps/types/DynamicType.h>
#include <fastrtps/types/DynamicTypeMember.h>
#include <fastrtps/types/MemberDescriptor.h>
#include <fastrtps/types/TypeDescriptor.h>

namespace svr::dds {

namespace types = eprosima::fastrtps::types;

namespace {

bool IsPrimitive(types::TypeKind kind) {
  switch (kind) {
    case types::TK_BOOLEAN: case types::TK_BYTE: case types::TK_INT16: case types::TK_INT32:
    case types::TK_INT64: case types::TK_UINT16: case types::TK_UINT32: case types::TK_UINT64:
    case types::TK_FLOAT32: case types::TK_FLOAT64: case types::TK_FLOAT128: case types::TK_CHAR8:
    case types::TK_CHAR16: case types::TK_STRING8: case types::TK_STRING16: case types::TK_ENUM:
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
    case types::TK_STRING8: return "string";
    case types::TK_STRUCTURE: return "struct";
    default: return "kind " + std::to_string(static_cast<int>(kind));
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

std::string Quote(const std::string& text) {
  if (!text.empty() && text.find_first_of(":#'\"\n[]{},&*!|>%@`") == std::string::npos &&
      text.front() != ' ' && text.back() != ' ') {
    return text;
  }
  std::string quoted = "'";
  for (char c : text) quoted += (c == '\'') ? std::string("''") : std::string(1, c);
  return quoted + "'";
}

std::string PrimitiveToString(types::DynamicData& data, types::MemberId id, types::TypeKind kind) {
  switch (kind) {
    case types::TK_BOOLEAN: return data.get_bool_value(id) ? "true" : "false";
    case types::TK_BYTE: return std::to_string(static_cast<unsigned>(data.get_byte_value(id)));
    case types::TK_INT16: return std::to_string(data.get_int16_value(id));
    case types::TK_INT32: return std::to_string(data.get_int32_value(id));
    case types::TK_INT64: return std::to_string(data.get_int64_value(id));
    case types::TK_UINT16: return std::to_string(data.get_uint16_value(id));
    case types::TK_UINT32: return std::to_string(data.get_uint32_value(id));
    case types::TK_UINT64: return std::to_string(data.get_uint64_value(id));
    case types::TK_FLOAT32: return FormatDouble(data.get_float32_value(id));
    case types::TK_FLOAT64: return FormatDouble(data.get_float64_value(id));
    case types::TK_FLOAT128: return FormatDouble(static_cast<double>(data.get_float128_value(id)));
    case types::TK_CHAR8: return Quote(std::string(1, data.get_char8_value(id)));
    case types::TK_CHAR16: return std::to_string(static_cast<long>(data.get_char16_value(id)));
    case types::TK_STRING8: return Quote(data.get_string_value(id));
    case types::TK_STRING16: return "<wstring>";
    case types::TK_ENUM: return std::to_string(data.get_uint32_value(id));
    default: return "<unsupported>";
  }
}

// Fast DDS 2.9 keys sequence and array elements by their index; get_member_id_at_index()
// returns MEMBER_ID_INVALID for array elements, so it cannot be used here.
types::MemberId ElementId(std::size_t index) { return static_cast<types::MemberId>(index); }

class Printer {
 public:
  Printer(std::ostream& out, const PrintOptions& options) : out_(out), options_(options) {}

  void Struct(types::DynamicData& data, const types::DynamicType_ptr& type, int indent) {
    std::map<types::MemberId, types::DynamicTypeMember*> members;
    type->get_all_members(members);
    for (const auto& [id, member] : members) {
      const types::DynamicType_ptr member_type = member->get_descriptor()->get_type();
      Field(data, id, member->get_name(), member_type, indent);
    }
  }

 private:
  void Field(types::DynamicData& parent, types::MemberId id, const std::string& name,
             const types::DynamicType_ptr& type, int indent) {
    const std::string pad(static_cast<std::size_t>(indent) * 2, ' ');
    const types::TypeKind kind = type->get_kind();
    if (IsPrimitive(kind)) {
      out_ << pad << name << ": " << PrimitiveToString(parent, id, kind) << "\n";
      return;
    }
    types::DynamicData* child = parent.loan_value(id);
    if (child == nullptr) {
      out_ << pad << name << ": <unreadable>\n";
      return;
    }
    if (kind == types::TK_STRUCTURE) {
      out_ << pad << name << ":\n";
      Struct(*child, type, indent + 1);
    } else if (kind == types::TK_SEQUENCE || kind == types::TK_ARRAY) {
      Collection(*child, type, name, indent);
    } else {
      out_ << pad << name << ": <" << KindName(kind) << ">\n";
    }
    parent.return_loaned_value(child);
  }

  void Collection(types::DynamicData& data, const types::DynamicType_ptr& type, const std::string& name, int indent) {
    const std::string pad(static_cast<std::size_t>(indent) * 2, ' ');
    const types::DynamicType_ptr element_type = type->get_descriptor()->get_element_type();
    const types::TypeKind element_kind = element_type->get_kind();
    const std::size_t count = type->get_kind() == types::TK_ARRAY ? type->get_total_bounds() : data.get_item_count();
    if (IsPrimitive(element_kind)) {
      const bool summarise = count > options_.max_elements;
      const std::size_t shown = summarise ? std::min(count, options_.summary_elements) : count;
      out_ << pad << name << ": " << (summarise ? "<" + std::to_string(count) + " x " + KindName(element_kind) + ": " : "[");
      for (std::size_t i = 0; i < shown; ++i) {
        if (i > 0) out_ << ", ";
        out_ << PrimitiveToString(data, ElementId(i), element_kind);
      }
      out_ << (summarise ? ", ...>" : "]") << "\n";
      return;
    }
    if (count == 0) {
      out_ << pad << name << ": []\n";
      return;
    }
    out_ << pad << name << ":\n";
    const std::size_t shown = std::min(count, options_.max_elements);
    for (std::size_t i = 0; i < shown; ++i) {
      types::DynamicData* element = data.loan_value(ElementId(i));
      if (element == nullptr) continue;
      out_ << pad << "- ";
      std::ostringstream nested;
      Printer(nested, options_).Struct(*element, element_type, indent + 1);
      // The first nested line continues after "- "; the rest keep their indentation.
      std::string text = nested.str();
      const std::size_t strip = static_cast<std::size_t>(indent + 1) * 2;
      if (text.size() >= strip) text = text.substr(strip);
      out_ << text;
      data.return_loaned_value(element);
    }
    if (shown < count) out_ << pad << "- <" << (count - shown) << " more>\n";
  }

  std::ostream& out_;
  const PrintOptions& options_;
};

}  // namespace

void PrintDynamicData(types::DynamicData& data, const types::DynamicType_ptr& type, std::ostream& out,
                      const PrintOptions& options) {
  Printer(out, options).Struct(data, type, 0);
}

}  // namespace svr::dds
