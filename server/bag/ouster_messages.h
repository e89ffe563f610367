// Copyright 2024 Orchard4D authors.
//
// ouster_ros/PacketMsg ("uint8[] buf"), the message ouster_ros records raw
// lidar and IMU packets in. Debian has no ouster_ros package, so its type,
// MD5 and serializer are declared here for rosbag's instantiate<>().

#ifndef ORCHARD_SERVER_BAG_OUSTER_MESSAGES_H_
#define ORCHARD_SERVER_BAG_OUSTER_MESSAGES_H_

#include <ros/message_traits.h>
#include <ros/serialization.h>

#include <cstdint>
#include <vector>

namespace ouster_ros {
struct PacketMsg {
  std::vector<uint8_t> buf;
};
}  // namespace ouster_ros

namespace ros::message_traits {
template <>
struct MD5Sum<ouster_ros::PacketMsg> {
  static const char* value() { return "4f7b5949e76f86d01e96b0e33ba9b5e3"; }
  static const char* value(const ouster_ros::PacketMsg&) { return value(); }
};
template <>
struct DataType<ouster_ros::PacketMsg> {
  static const char* value() { return "ouster_ros/PacketMsg"; }
  static const char* value(const ouster_ros::PacketMsg&) { return value(); }
};
template <>
struct Definition<ouster_ros::PacketMsg> {
  static const char* value() { return "uint8[] buf\n"; }
  static const char* value(const ouster_ros::PacketMsg&) { return value(); }
};
}  // namespace ros::message_traits

namespace ros::serialization {
template <>
struct Serializer<ouster_ros::PacketMsg> {
  template <typename Stream, typename T>
  inline static void allInOne(Stream& stream, T m) {
    stream.next(m.buf);
  }
  ROS_DECLARE_ALLINONE_SERIALIZER
};
}  // namespace ros::serialization

#endif  // ORCHARD_SERVER_BAG_OUSTER_MESSAGES_H_
