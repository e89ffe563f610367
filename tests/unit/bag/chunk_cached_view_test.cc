// Copyright 2024 Orchard4D authors.
//
// ChunkCachedView against one rosbag::View over the same bag: the same messages in the same
// order, with fewer chunk loads where the bag was written out of time order.

#include "server/bag/chunk_cached_view.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <std_msgs/String.h>
#include <std_msgs/UInt32.h>

#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "gtest/gtest.h"
#include "server/bag/bag_error.h"
#include "tests/unit/bag/test_bag_writer.h"

namespace orchard::bag {
namespace {

using ::orchard::bag::testing::TempPath;
using Message = std::tuple<std::string, uint64_t, uint32_t>;  // topic, bag time ns, payload

constexpr int kSteps = 60;
constexpr size_t kLargeBytes = 3000;  // over the chunk threshold: each closes its chunk

void WriteLarge(rosbag::Bag& bag, const std::string& topic, const ros::Time& t, int i) {
  std_msgs::String m;
  m.data = std::to_string(i);
  m.data.resize(kLargeBytes, ' ');
  bag.write(topic, t, m);
}

void WriteSmall(rosbag::Bag& bag, const std::string& topic, const ros::Time& t, int i) {
  std_msgs::UInt32 m;
  m.data = static_cast<uint32_t>(i);
  bag.write(topic, t, m);
}

// As the simulator writes a session: each step a large /scan, then its /odom stamped at the
// scan's end, then an /imu sample, a large /image and a large /mask from within the scan. Each
// large message closes its chunk, so /odom lands with the /image while the bag's time order
// reads it after the /mask, from the chunk before.
std::string WriteInterleavedBag(const std::string& name, rosbag::compression::CompressionType c) {
  const std::string path = TempPath(name);
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setCompression(c);
  bag.setChunkThreshold(2048);
  for (int i = 0; i < kSteps; ++i) {
    const ros::Time t(1000.0 + 0.1 * i);
    WriteLarge(bag, "/scan", t, i);
    WriteSmall(bag, "/odom", t + ros::Duration(0.1), i);
    WriteSmall(bag, "/imu", t + ros::Duration(0.03), i);
    WriteLarge(bag, "/image", t + ros::Duration(0.05), i);
    WriteLarge(bag, "/mask", t + ros::Duration(0.05), i);
  }
  bag.close();
  return path;
}

Message Read(const rosbag::MessageInstance& m) {
  if (auto small = m.instantiate<std_msgs::UInt32>()) {
    return {m.getTopic(), m.getTime().toNSec(), small->data};
  }
  auto large = m.instantiate<std_msgs::String>();
  EXPECT_TRUE(large && large->data.size() == kLargeBytes);
  return {m.getTopic(), m.getTime().toNSec(),
          large ? static_cast<uint32_t>(std::stoul(large->data)) : 0u};
}

std::vector<Message> ReadWithOneView(const std::string& path,
                                     const std::vector<std::string>& topics) {
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery(topics));
  std::vector<Message> out;
  for (const rosbag::MessageInstance& m : view) out.push_back(Read(m));
  return out;
}

struct CachedRead {
  std::vector<Message> messages;
  int64_t chunk_loads = 0;
  int readers = 0;
};

CachedRead ReadCached(const std::string& path, const std::vector<std::string>& topics, int readers,
                      size_t stop_after = 0) {
  absl::StatusOr<std::unique_ptr<BagFile>> file = BagFile::Open(path);
  EXPECT_TRUE(file.ok()) << file.status();
  CachedRead out;
  const absl::Status status = RunGuarded(path, [&] {
    ChunkCachedView view(**file, topics, readers);
    view.ForEach([&](const rosbag::MessageInstance& m) {
      out.messages.push_back(Read(m));
      return stop_after == 0 || out.messages.size() < stop_after;
    });
    out.chunk_loads = view.chunk_loads();
    out.readers = view.readers();
    return absl::OkStatus();
  });
  EXPECT_TRUE(status.ok()) << status;
  return out;
}

class ChunkCachedViewTest : public ::testing::TestWithParam<rosbag::compression::CompressionType> {
};

TEST_P(ChunkCachedViewTest, ReadsWhatOneViewReadsWithFewerChunkLoads) {
  const std::string path = WriteInterleavedBag("interleaved.bag", GetParam());
  const std::vector<std::string> topics = {"/scan", "/odom", "/imu", "/image", "/mask"};
  const std::vector<Message> reference = ReadWithOneView(path, topics);
  ASSERT_EQ(reference.size(), static_cast<size_t>(kSteps * 5));

  absl::StatusOr<std::unique_ptr<BagFile>> file = BagFile::Open(path);
  ASSERT_TRUE(file.ok()) << file.status();
  const auto& chunks = (*file)->layout().message_chunks;
  ASSERT_EQ(chunks.size(), 5u);
  for (const std::string& topic : topics) {
    EXPECT_EQ(chunks.at(topic).size(), static_cast<size_t>(kSteps)) << topic;
  }
  const int64_t chunk_count = (*file)->layout().chunk_count;
  EXPECT_EQ(chunk_count, 3 * kSteps);

  const CachedRead one = ReadCached(path, topics, 1);
  EXPECT_EQ(one.messages, reference);
  const CachedRead three = ReadCached(path, topics, 3);
  EXPECT_EQ(three.readers, 3);
  EXPECT_EQ(three.messages, reference);
  // One reader goes back for each /odom (and forward again); three load each chunk once.
  EXPECT_GE(one.chunk_loads, chunk_count + kSteps);
  EXPECT_EQ(three.chunk_loads, chunk_count);
}

TEST_P(ChunkCachedViewTest, StopsWhenTheVisitorSaysSo) {
  const std::string path = WriteInterleavedBag("interleaved-stop.bag", GetParam());
  const CachedRead read = ReadCached(path, {"/odom", "/mask"}, 3, 7);
  const std::vector<Message> reference = ReadWithOneView(path, {"/odom", "/mask"});
  ASSERT_EQ(read.messages.size(), 7u);
  EXPECT_EQ(read.messages, std::vector<Message>(reference.begin(), reference.begin() + 7));
}

// Jobs of two orchards open, read and close bags at the same time; rosbag's plugin loader is not
// safe for that by itself (rosbag_lock.h).
TEST(ConcurrentBags, ThreadsOpenReadAndCloseBagsAtOnce) {
  const std::string path = WriteInterleavedBag("concurrent.bag", rosbag::compression::LZ4);
  const std::vector<Message> reference = ReadWithOneView(path, {"/odom", "/mask"});
  constexpr int kThreads = 4, kRounds = 25;
  std::vector<int> good(kThreads, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int r = 0; r < kRounds; ++r) {
        const CachedRead read = ReadCached(path, {"/odom", "/mask"}, 1 + r % 3, 5);
        good[t] += read.messages == std::vector<Message>(reference.begin(), reference.begin() + 5);
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (int t = 0; t < kThreads; ++t) EXPECT_EQ(good[t], kRounds) << "thread " << t;
}

INSTANTIATE_TEST_SUITE_P(Compression, ChunkCachedViewTest,
                         ::testing::Values(rosbag::compression::Uncompressed,
                                           rosbag::compression::LZ4, rosbag::compression::BZ2));

}  // namespace
}  // namespace orchard::bag
