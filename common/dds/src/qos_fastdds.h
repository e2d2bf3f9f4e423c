// Internal: TopicQos -> Fast DDS QoS. Kept out of the public headers so that users of
// svr/dds/qos.h do not pull in Fast DDS.
#pragma once

#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "svr/dds/qos.h"

namespace svr::dds::detail {

/// The writer QoS for @p qos; an XML profile "svr_<class>_writer", if loaded, replaces it.
eprosima::fastdds::dds::DataWriterQos ToWriterQos(const TopicQos& qos,
                                                  eprosima::fastdds::dds::Publisher& publisher,
                                                  bool* from_profile = nullptr);
/// The reader QoS for @p qos; an XML profile "svr_<class>_reader", if loaded, replaces it.
eprosima::fastdds::dds::DataReaderQos ToReaderQos(const TopicQos& qos,
                                                  eprosima::fastdds::dds::Subscriber& subscriber,
                                                  bool* from_profile = nullptr);

}  // namespace svr::dds::detail
