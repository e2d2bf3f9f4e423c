#include "svr/msgs/pointcloud2.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <string>

#include "svr/msgs/conversion_error.h"
#include "svr/msgs/time.h"

namespace svr::msgs {
namespace {

namespace field_type = sensor_msgs::msg::PointField_Constants;

constexpr bool kHostIsBigEndian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;

// Bytes of one element of a PointField datatype; 0 for an unknown datatype.
std::uint32_t DatatypeSize(std::uint8_t type) {
  switch (type) {
    case field_type::INT8:
    case field_type::UINT8: return 1;
    case field_type::INT16:
    case field_type::UINT16: return 2;
    case field_type::INT32:
    case field_type::UINT32:
    case field_type::FLOAT32: return 4;
    case field_type::FLOAT64: return 8;
    default: return 0;
  }
}

std::string DatatypeName(std::uint8_t type) {
  switch (type) {
    case field_type::INT8: return "INT8";
    case field_type::UINT8: return "UINT8";
    case field_type::INT16: return "INT16";
    case field_type::UINT16: return "UINT16";
    case field_type::INT32: return "INT32";
    case field_type::UINT32: return "UINT32";
    case field_type::FLOAT32: return "FLOAT32";
    case field_type::FLOAT64: return "FLOAT64";
    default: return "unknown";
  }
}

// Reads a T at a possibly unaligned address, reversing its bytes if `swap`.
template <typename T>
T Load(const std::uint8_t* bytes, bool swap) {
  std::uint8_t buffer[sizeof(T)];
  std::memcpy(buffer, bytes, sizeof(T));
  if (swap) std::reverse(buffer, buffer + sizeof(T));
  T value;
  std::memcpy(&value, buffer, sizeof(T));
  return value;
}

// Writes `value` little-endian at a possibly unaligned address.
template <typename T>
void StoreLittleEndian(std::uint8_t* bytes, T value) {
  std::memcpy(bytes, &value, sizeof(T));
  if (kHostIsBigEndian) std::reverse(bytes, bytes + sizeof(T));
}

// Where a field sits in a point and how to read it; absent if !present.
struct FieldSlot {
  bool present = false;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;

  double Read(const std::uint8_t* point, bool swap) const {
    const std::uint8_t* bytes = point + offset;
    switch (datatype) {
      case field_type::INT8: return Load<std::int8_t>(bytes, swap);
      case field_type::UINT8: return Load<std::uint8_t>(bytes, swap);
      case field_type::INT16: return Load<std::int16_t>(bytes, swap);
      case field_type::UINT16: return Load<std::uint16_t>(bytes, swap);
      case field_type::INT32: return Load<std::int32_t>(bytes, swap);
      case field_type::UINT32: return Load<std::uint32_t>(bytes, swap);
      case field_type::FLOAT32: return Load<float>(bytes, swap);
      default: return Load<double>(bytes, swap);  // FLOAT64; others rejected by ParseLayout
    }
  }
};

enum class TimeKind { kNone, kRelativeSeconds, kRelativeNanoseconds, kAbsoluteSeconds };

struct Layout {
  FieldSlot x, y, z, intensity, ring, time;
  TimeKind time_kind = TimeKind::kNone;
  bool swap = false;  // the cloud's byte order differs from the host's
  // For TimeKind::kAbsoluteSeconds: the header stamp, split to keep the subtraction exact.
  double stamp_sec = 0;
  double stamp_fraction_s = 0;
};

const sensor_msgs::msg::PointField* FindField(const sensor_msgs::msg::PointCloud2& cloud,
                                              const std::string& name) {
  for (const auto& field : cloud.fields()) {
    if (field.name() == name) return &field;
  }
  return nullptr;
}

// A slot for field `name` if the cloud has it, checking count and datatype.
FieldSlot Slot(const sensor_msgs::msg::PointCloud2& cloud, const std::string& name,
               std::initializer_list<std::uint8_t> accepted) {
  const sensor_msgs::msg::PointField* field = FindField(cloud, name);
  if (field == nullptr) return {};
  if (field->count() != 1) {
    throw ConversionError("PointCloud2: field '" + name + "' count " +
                          std::to_string(field->count()) + " != 1");
  }
  if (std::find(accepted.begin(), accepted.end(), field->datatype()) == accepted.end()) {
    std::string names;
    for (const std::uint8_t type : accepted) {
      names += (names.empty() ? "" : " or ") + DatatypeName(type);
    }
    throw ConversionError("PointCloud2: field '" + name + "' datatype " +
                          std::to_string(field->datatype()) + " (" +
                          DatatypeName(field->datatype()) + ") is not " + names);
  }
  return {true, field->offset(), field->datatype()};
}

FieldSlot RequiredSlot(const sensor_msgs::msg::PointCloud2& cloud, const std::string& name) {
  FieldSlot slot = Slot(cloud, name, {field_type::FLOAT32, field_type::FLOAT64});
  if (!slot.present) {
    std::string names;
    for (const auto& field : cloud.fields()) names += (names.empty() ? "" : ", ") + field.name();
    throw ConversionError("PointCloud2: missing field '" + name + "' (fields: " + names + ")");
  }
  return slot;
}

// Checks the cloud's sizes and fields and locates x, y, z and, if `with_attributes`,
// intensity, ring and time.
Layout ParseLayout(const sensor_msgs::msg::PointCloud2& cloud, bool with_attributes) {
  const std::uint64_t width = cloud.width();
  const std::uint64_t height = cloud.height();
  const std::uint64_t point_step = cloud.point_step();
  const std::uint64_t row_step = cloud.row_step();
  if (point_step == 0 && width > 0) {
    throw ConversionError("PointCloud2: point_step 0 with width " + std::to_string(width));
  }
  if (row_step < width * point_step) {
    throw ConversionError("PointCloud2: row_step " + std::to_string(row_step) + " < width " +
                          std::to_string(width) + " * point_step " + std::to_string(point_step));
  }
  if (cloud.data().size() < row_step * height) {
    throw ConversionError("PointCloud2: data size " + std::to_string(cloud.data().size()) +
                          " < row_step " + std::to_string(row_step) + " * height " +
                          std::to_string(height));
  }

  const auto& fields = cloud.fields();
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const auto& field = fields[i];
    const std::uint64_t size = DatatypeSize(field.datatype());
    if (size == 0) {
      throw ConversionError("PointCloud2: field '" + field.name() + "' has unknown datatype " +
                            std::to_string(field.datatype()));
    }
    const std::uint64_t end = field.offset() + size * field.count();
    if (end > point_step) {
      throw ConversionError("PointCloud2: field '" + field.name() + "' ends at byte " +
                            std::to_string(end) + " (offset " + std::to_string(field.offset()) +
                            " + " + std::to_string(size) + " * count " +
                            std::to_string(field.count()) + ") beyond point_step " +
                            std::to_string(point_step));
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (fields[j].name() == field.name()) {
        throw ConversionError("PointCloud2: duplicate field name '" + field.name() + "'");
      }
    }
  }

  Layout layout;
  layout.swap = cloud.is_bigendian() != kHostIsBigEndian;
  layout.x = RequiredSlot(cloud, "x");
  layout.y = RequiredSlot(cloud, "y");
  layout.z = RequiredSlot(cloud, "z");
  if (!with_attributes) return layout;

  layout.intensity = Slot(cloud, "intensity",
                          {field_type::FLOAT32, field_type::FLOAT64, field_type::UINT8, field_type::UINT16});
  layout.ring = Slot(cloud, "ring", {field_type::UINT8, field_type::UINT16});
  if ((layout.time = Slot(cloud, "time", {field_type::FLOAT32, field_type::FLOAT64})).present) {
    layout.time_kind = TimeKind::kRelativeSeconds;
  } else if ((layout.time = Slot(cloud, "t", {field_type::UINT32})).present) {
    layout.time_kind = TimeKind::kRelativeNanoseconds;
  } else if ((layout.time = Slot(cloud, "timestamp", {field_type::FLOAT64})).present) {
    layout.time_kind = TimeKind::kAbsoluteSeconds;
    try {
      ToNanoseconds(cloud.header().stamp());  // validates the stamp
    } catch (const ConversionError& error) {
      throw ConversionError(std::string("PointCloud2: header.stamp for field 'timestamp': ") +
                            error.what());
    }
    layout.stamp_sec = cloud.header().stamp().sec();
    layout.stamp_fraction_s = cloud.header().stamp().nanosec() * 1e-9;
  }
  return layout;
}

// Calls visit(point_bytes) for each point, row by row.
template <typename Visit>
void ForEachPoint(const sensor_msgs::msg::PointCloud2& cloud, Visit&& visit) {
  const std::uint8_t* data = cloud.data().data();
  for (std::uint64_t row = 0; row < cloud.height(); ++row) {
    const std::uint8_t* row_bytes = data + row * cloud.row_step();
    for (std::uint64_t column = 0; column < cloud.width(); ++column) {
      visit(row_bytes + column * cloud.point_step());
    }
  }
}

Eigen::Vector3f ReadPosition(const Layout& layout, const std::uint8_t* point) {
  return {static_cast<float>(layout.x.Read(point, layout.swap)),
          static_cast<float>(layout.y.Read(point, layout.swap)),
          static_cast<float>(layout.z.Read(point, layout.swap))};
}

sensor_msgs::msg::PointField MakeField(const char* name, std::uint32_t offset, std::uint8_t type) {
  sensor_msgs::msg::PointField field;
  field.name(name);
  field.offset(offset);
  field.datatype(type);
  field.count(1);
  return field;
}

// A height-1, little-endian cloud of `count` points of `point_step` bytes, data zeroed.
sensor_msgs::msg::PointCloud2 MakeUnorganizedCloud(const std_msgs::msg::Header& header,
                                                   std::size_t count, std::uint32_t point_step) {
  const std::uint64_t row_step = static_cast<std::uint64_t>(count) * point_step;
  if (row_step > std::numeric_limits<std::uint32_t>::max()) {
    throw ConversionError("PointCloud2: " + std::to_string(count) + " points * point_step " +
                          std::to_string(point_step) + " exceed uint32 row_step");
  }
  sensor_msgs::msg::PointCloud2 cloud;
  cloud.header(header);
  cloud.height(1);
  cloud.width(static_cast<std::uint32_t>(count));
  cloud.is_bigendian(false);
  cloud.point_step(point_step);
  cloud.row_step(static_cast<std::uint32_t>(row_step));
  cloud.data().assign(row_step, 0);
  return cloud;
}

}  // namespace

LidarScan FromPointCloud2(const sensor_msgs::msg::PointCloud2& cloud) {
  const Layout layout = ParseLayout(cloud, /*with_attributes=*/true);
  LidarScan scan;
  scan.has_intensity = layout.intensity.present;
  scan.has_ring = layout.ring.present;
  scan.has_time = layout.time_kind != TimeKind::kNone;
  scan.points.reserve(static_cast<std::size_t>(cloud.width()) * cloud.height());
  ForEachPoint(cloud, [&](const std::uint8_t* bytes) {
    LidarPoint point;
    point.position = ReadPosition(layout, bytes);
    if (scan.has_intensity) {
      point.intensity = static_cast<float>(layout.intensity.Read(bytes, layout.swap));
    }
    if (scan.has_ring) point.ring = static_cast<std::uint16_t>(layout.ring.Read(bytes, layout.swap));
    const double time = layout.time.present ? layout.time.Read(bytes, layout.swap) : 0.0;
    switch (layout.time_kind) {
      case TimeKind::kNone: break;
      case TimeKind::kRelativeSeconds: point.time_offset_s = static_cast<float>(time); break;
      case TimeKind::kRelativeNanoseconds: point.time_offset_s = static_cast<float>(time * 1e-9); break;
      case TimeKind::kAbsoluteSeconds:
        // Absolute seconds (~1.7e9) keep ~2e-7 s in a double; subtracting the whole seconds
        // first is exact, so the offset keeps that resolution.
        point.time_offset_s = static_cast<float>((time - layout.stamp_sec) - layout.stamp_fraction_s);
        break;
    }
    if (!point.position.allFinite() || !std::isfinite(point.intensity) ||
        !std::isfinite(point.time_offset_s)) {
      ++scan.skipped_non_finite;
      return;
    }
    scan.points.push_back(point);
  });
  return scan;
}

sensor_msgs::msg::PointCloud2 ToPointCloud2(const std::vector<LidarPoint>& points,
                                            const std_msgs::msg::Header& header) {
  constexpr std::uint32_t kPointStep = 22;
  sensor_msgs::msg::PointCloud2 cloud = MakeUnorganizedCloud(header, points.size(), kPointStep);
  cloud.fields() = {MakeField("x", 0, field_type::FLOAT32),
                    MakeField("y", 4, field_type::FLOAT32),
                    MakeField("z", 8, field_type::FLOAT32),
                    MakeField("intensity", 12, field_type::FLOAT32),
                    MakeField("ring", 16, field_type::UINT16),
                    MakeField("time", 18, field_type::FLOAT32)};
  bool is_dense = true;
  std::uint8_t* bytes = cloud.data().data();
  for (const LidarPoint& point : points) {
    StoreLittleEndian(bytes + 0, point.position.x());
    StoreLittleEndian(bytes + 4, point.position.y());
    StoreLittleEndian(bytes + 8, point.position.z());
    StoreLittleEndian(bytes + 12, point.intensity);
    StoreLittleEndian(bytes + 16, point.ring);
    StoreLittleEndian(bytes + 18, point.time_offset_s);
    is_dense = is_dense && point.position.allFinite() && std::isfinite(point.intensity) &&
               std::isfinite(point.time_offset_s);
    bytes += kPointStep;
  }
  cloud.is_dense(is_dense);
  return cloud;
}

std::vector<Eigen::Vector3f> PositionsFromPointCloud2(const sensor_msgs::msg::PointCloud2& cloud) {
  const Layout layout = ParseLayout(cloud, /*with_attributes=*/false);
  std::vector<Eigen::Vector3f> positions;
  positions.reserve(static_cast<std::size_t>(cloud.width()) * cloud.height());
  ForEachPoint(cloud, [&](const std::uint8_t* bytes) {
    const Eigen::Vector3f position = ReadPosition(layout, bytes);
    if (position.allFinite()) positions.push_back(position);
  });
  return positions;
}

sensor_msgs::msg::PointCloud2 PositionsToPointCloud2(const std::vector<Eigen::Vector3f>& positions,
                                                     const std_msgs::msg::Header& header) {
  constexpr std::uint32_t kPointStep = 12;
  sensor_msgs::msg::PointCloud2 cloud = MakeUnorganizedCloud(header, positions.size(), kPointStep);
  cloud.fields() = {MakeField("x", 0, field_type::FLOAT32),
                    MakeField("y", 4, field_type::FLOAT32),
                    MakeField("z", 8, field_type::FLOAT32)};
  bool is_dense = true;
  std::uint8_t* bytes = cloud.data().data();
  for (const Eigen::Vector3f& position : positions) {
    StoreLittleEndian(bytes + 0, position.x());
    StoreLittleEndian(bytes + 4, position.y());
    StoreLittleEndian(bytes + 8, position.z());
    is_dense = is_dense && position.allFinite();
    bytes += kPointStep;
  }
  cloud.is_dense(is_dense);
  return cloud;
}

}  // namespace svr::msgs
