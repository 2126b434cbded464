// The options convention. Every algorithm's options are a plain struct with a
// default and a unit-bearing comment on each field, a `Check()` that returns a
// Status, and a static `Fields()` that describes each field once. From that one
// description come the JSON round trip, range checks and the GUI's forms.
//
//   struct WindowOptions {
//     int64_t window_us = 10000;  // accumulation window, microseconds
//     static const OptionFields<WindowOptions>& Fields();
//     Status Check() const { return Fields().CheckRanges(*this); }
//   };
//   const OptionFields<WindowOptions>& WindowOptions::Fields() {
//     static const auto f = OptionFields<WindowOptions>()
//         .add("window_us", &WindowOptions::window_us, "us", "accumulation window", 1, 1e9);
//     return f;
//   }
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/core/status.h"

namespace saccade {

enum class OptionKind { kBool, kInt, kDouble, kString, kChoice };

// What a form needs to show one field.
struct OptionFieldInfo {
  std::string name;         // JSON key and form label
  OptionKind kind = OptionKind::kDouble;
  std::string unit;         // "us", "px", "" ...
  std::string help;         // one line for tooltips and --help
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices;  // for kChoice (a string field restricted to these)
};

template <class T>
class OptionFields {
 public:
  using Member = std::variant<bool T::*, int T::*, int64_t T::*, double T::*, std::string T::*>;

  OptionFields& add(const char* name, bool T::*m, const char* help) {
    return push(Info(name, OptionKind::kBool, "", help), m);
  }
  OptionFields& add(const char* name, int T::*m, const char* unit, const char* help,
                    double min = -kInf, double max = kInf) {
    return push(Info(name, OptionKind::kInt, unit, help, min, max), m);
  }
  OptionFields& add(const char* name, int64_t T::*m, const char* unit, const char* help,
                    double min = -kInf, double max = kInf) {
    return push(Info(name, OptionKind::kInt, unit, help, min, max), m);
  }
  OptionFields& add(const char* name, double T::*m, const char* unit, const char* help,
                    double min = -kInf, double max = kInf) {
    return push(Info(name, OptionKind::kDouble, unit, help, min, max), m);
  }
  OptionFields& add(const char* name, std::string T::*m, const char* help) {
    return push(Info(name, OptionKind::kString, "", help), m);
  }
  OptionFields& add_choice(const char* name, std::string T::*m, std::vector<std::string> choices,
                           const char* help) {
    OptionFieldInfo info = Info(name, OptionKind::kChoice, "", help);
    info.choices = std::move(choices);
    return push(std::move(info), m);
  }

  size_t size() const { return infos_.size(); }
  const OptionFieldInfo& info(size_t i) const { return infos_[i]; }
  const std::vector<OptionFieldInfo>& infos() const { return infos_; }

  // The value of field i as JSON.
  nlohmann::json get(const T& o, size_t i) const {
    return std::visit([&](auto m) { return nlohmann::json(o.*m); }, members_[i]);
  }

  // Sets field i from JSON, checking the type and range; leaves `o` unchanged on error.
  Status set(T* o, size_t i, const nlohmann::json& v) const {
    const OptionFieldInfo& f = infos_[i];
    return std::visit(
        [&](auto m) -> Status {
          using V = std::decay_t<decltype(o->*m)>;
          V value{};
          if constexpr (std::is_same_v<V, bool>) {
            if (!v.is_boolean()) return TypeError(f, "true or false", v);
            value = v.get<bool>();
          } else if constexpr (std::is_same_v<V, std::string>) {
            if (!v.is_string()) return TypeError(f, "a string", v);
            value = v.get<std::string>();
          } else if constexpr (std::is_integral_v<V>) {
            if (v.is_number_float()) {
              const double d = v.get<double>();
              if (d != std::floor(d)) return TypeError(f, "an integer", v);
              value = static_cast<V>(d);
            } else if (v.is_number_integer()) {
              value = v.get<V>();
            } else {
              return TypeError(f, "an integer", v);
            }
          } else {
            if (!v.is_number()) return TypeError(f, "a number", v);
            value = v.get<double>();
          }
          V old = o->*m;
          o->*m = value;
          Status st = CheckField(*o, i);
          if (!st.ok()) o->*m = old;
          return st;
        },
        members_[i]);
  }

  // Range and choice checks of every field.
  Status CheckRanges(const T& o) const {
    for (size_t i = 0; i < infos_.size(); ++i) SACCADE_RETURN_IF_ERROR(CheckField(o, i));
    return Status::Ok();
  }

  nlohmann::json ToJson(const T& o) const {
    nlohmann::json j = nlohmann::json::object();
    for (size_t i = 0; i < infos_.size(); ++i) j[infos_[i].name] = get(o, i);
    return j;
  }

  // Fields absent from `j` keep their current value; unknown keys are an error
  // (a typo must not be silently ignored). Ends with T::Check().
  Status FromJson(const nlohmann::json& j, T* o) const {
    if (!j.is_object()) return Status::InvalidArgument("options must be a JSON object");
    T tmp = *o;
    for (auto it = j.begin(); it != j.end(); ++it) {
      const int i = find(it.key());
      if (i < 0) return Status::InvalidArgument("unknown option '" + it.key() + "'; known: " + names());
      SACCADE_RETURN_IF_ERROR(set(&tmp, static_cast<size_t>(i), it.value()));
    }
    SACCADE_RETURN_IF_ERROR(tmp.Check());
    *o = std::move(tmp);
    return Status::Ok();
  }

  int find(const std::string& name) const {
    for (size_t i = 0; i < infos_.size(); ++i)
      if (infos_[i].name == name) return static_cast<int>(i);
    return -1;
  }

  std::string names() const {
    std::string s;
    for (const auto& f : infos_) s += (s.empty() ? "" : ", ") + f.name;
    return s;
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  static OptionFieldInfo Info(const char* name, OptionKind kind, const char* unit, const char* help,
                              double min = -kInf, double max = kInf) {
    OptionFieldInfo i;
    i.name = name;
    i.kind = kind;
    i.unit = unit;
    i.help = help;
    i.min = min;
    i.max = max;
    return i;
  }

  OptionFields& push(OptionFieldInfo info, Member m) {
    infos_.push_back(std::move(info));
    members_.push_back(m);
    return *this;
  }

  static Status TypeError(const OptionFieldInfo& f, const char* want, const nlohmann::json& got) {
    return Status::InvalidArgument("option '" + f.name + "' must be " + want + ", got " + got.dump());
  }

  Status CheckField(const T& o, size_t i) const {
    const OptionFieldInfo& f = infos_[i];
    return std::visit(
        [&](auto m) -> Status {
          using V = std::decay_t<decltype(o.*m)>;
          if constexpr (std::is_same_v<V, std::string>) {
            if (f.kind == OptionKind::kChoice) {
              for (const auto& c : f.choices)
                if (c == o.*m) return Status::Ok();
              std::string all;
              for (const auto& c : f.choices) all += (all.empty() ? "" : ", ") + c;
              return Status::InvalidArgument("option '" + f.name + "' is '" + o.*m + "'; choose one of " + all);
            }
            return Status::Ok();
          } else if constexpr (std::is_same_v<V, bool>) {
            return Status::Ok();
          } else {
            const double v = static_cast<double>(o.*m);
            if (std::isnan(v) || v < f.min || v > f.max) {
              std::ostringstream os;
              os << "option '" << f.name << "' = " << v << (f.unit.empty() ? "" : " ") << f.unit
                 << " is outside [" << f.min << ", " << f.max << "]";
              return Status::InvalidArgument(os.str());
            }
            return Status::Ok();
          }
        },
        members_[i]);
  }

  std::vector<OptionFieldInfo> infos_;
  std::vector<Member> members_;
};

// Free helpers for any options struct with Fields() and Check().
template <class T>
nlohmann::json OptionsToJson(const T& o) {
  return T::Fields().ToJson(o);
}

template <class T>
Result<T> OptionsFromJson(const nlohmann::json& j) {
  T o;
  Status st = T::Fields().FromJson(j, &o);
  if (!st.ok()) return st;
  return o;
}

}  // namespace saccade
