#include "exo/monitor/recording.hpp"

#include <time.h>

#include <map>

namespace exo::monitor {

TopicMcap::TopicMcap(const std::string& path, const std::string& idl_text,
                     std::span<const Topic> topics)
    : w_(path), channel_(kTopics, -1) {
  std::map<std::string, std::uint16_t> schemas;
  for (const Topic t : topics) {
    auto it = schemas.find(type_name(t));
    if (it == schemas.end())
      it = schemas.emplace(type_name(t), w_.add_schema(type_name(t), "omgidl", idl_text)).first;
    channel_[static_cast<std::size_t>(t)] = w_.add_channel(it->second, topic_name(t), "cdr");
  }
}

void TopicMcap::write(Topic topic, std::span<const std::uint8_t> cdr, std::uint64_t time_ns) {
  const int channel = channel_[static_cast<std::size_t>(topic)];
  if (channel < 0 || cdr.empty()) return;
  w_.write(static_cast<std::uint16_t>(channel), sequence_++, time_ns, time_ns, cdr.data(),
           cdr.size());
}

std::uint16_t TopicMcap::add_json_channel(const std::string& topic, const std::string& schema_name,
                                          std::string_view json_schema) {
  return w_.add_channel(w_.add_schema(schema_name, "jsonschema", std::string(json_schema)), topic,
                        "json");
}

void TopicMcap::write_json(std::uint16_t channel, std::string_view text, std::uint64_t time_ns) {
  w_.write(channel, sequence_++, time_ns, time_ns,
           reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

std::uint64_t wall_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ull +
         static_cast<std::uint64_t>(ts.tv_nsec);
}

}  // namespace exo::monitor
