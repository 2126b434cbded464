#include "engine/io/recording.h"

#include <nlohmann/json.hpp>

namespace saccade::io {

void to_json(nlohmann::json& j, const SourceInfo& i) {
  nlohmann::json streams = nlohmann::json::array();
  for (const auto& s : i.streams)
    streams.push_back({{"name", s.name}, {"kind", s.kind}, {"count", s.count},
                       {"t_first_us", s.t_first_us}, {"t_last_us", s.t_last_us}});
  j = nlohmann::json{{"path", i.path},
                     {"format", i.format},
                     {"width", i.width},
                     {"height", i.height},
                     {"geometry_from_data", i.geometry_from_data},
                     {"events", i.event_count},
                     {"on_events", i.on_events},
                     {"t_first_us", i.t_first_us},
                     {"t_last_us", i.t_last_us},
                     {"metadata", i.metadata},
                     {"streams", streams},
                     {"warnings", i.warnings}};
}

void from_json(const nlohmann::json& j, SourceInfo& i) {
  i.path = j.value("path", "");
  i.format = j.value("format", "");
  i.width = j.value("width", 0);
  i.height = j.value("height", 0);
  i.geometry_from_data = j.value("geometry_from_data", false);
  i.event_count = j.value("events", uint64_t{0});
  i.on_events = j.value("on_events", uint64_t{0});
  i.t_first_us = j.value("t_first_us", int64_t{0});
  i.t_last_us = j.value("t_last_us", int64_t{0});
  i.metadata = j.value("metadata", std::map<std::string, std::string>{});
  i.warnings = j.value("warnings", std::vector<std::string>{});
  i.streams.clear();
  if (j.contains("streams")) {
    for (const auto& s : j.at("streams")) {
      StreamInfo si;
      si.name = s.value("name", "");
      si.kind = s.value("kind", "");
      si.count = s.value("count", uint64_t{0});
      si.t_first_us = s.value("t_first_us", int64_t{0});
      si.t_last_us = s.value("t_last_us", int64_t{0});
      i.streams.push_back(si);
    }
  }
}

}  // namespace saccade::io
