// SPDX-License-Identifier: MIT
#include "pose_config.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace poselod {
namespace {

using json = nlohmann::json;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

bool parse_param(const json& j, double unit, const std::string& where, ParamDistribution* out, std::string* error) {
  if (j.is_number()) {
    *out = ParamDistribution::fixed(j.get<double>() * unit);
    return true;
  }
  if (j.is_array() && j.size() == 2 && j[0].is_number() && j[1].is_number()) {
    const double lo = j[0].get<double>() * unit, hi = j[1].get<double>() * unit;
    if (!(lo <= hi)) {
      *error = where + ": the range [lo, hi] must have lo <= hi";
      return false;
    }
    *out = lo == hi ? ParamDistribution::fixed(lo) : ParamDistribution::box(lo, hi);
    return true;
  }
  if (j.is_object() && j.contains("mean") && j.contains("sigma") && j["mean"].is_number() && j["sigma"].is_number()) {
    const double mean = j["mean"].get<double>() * unit, sigma = j["sigma"].get<double>() * unit;
    double lo = mean - 3 * sigma, hi = mean + 3 * sigma;
    if (j.contains("limits")) {
      const json& l = j["limits"];
      if (!l.is_array() || l.size() != 2 || !l[0].is_number() || !l[1].is_number()) {
        *error = where + ": \"limits\" must be [lo, hi]";
        return false;
      }
      lo = l[0].get<double>() * unit;
      hi = l[1].get<double>() * unit;
    }
    if (!(sigma >= 0) || !(lo <= hi)) {
      *error = where + ": a Gaussian needs sigma >= 0 and limits lo <= hi";
      return false;
    }
    *out = ParamDistribution::gaussian(mean, sigma, lo, hi);
    return true;
  }
  *error = where + ": expected a number, [lo, hi] or {\"mean\", \"sigma\", \"limits\"}";
  return false;
}

bool parse_direction(const json& j, const std::string& where, BodyDirection* out, std::string* error) {
  static const std::pair<const char*, BodyDirection> kNames[] = {
      {"forward", BodyDirection::kForward}, {"back", BodyDirection::kBack}, {"up", BodyDirection::kUp},
      {"down", BodyDirection::kDown},       {"out", BodyDirection::kOut},   {"in", BodyDirection::kIn}};
  if (j.is_string())
    for (const auto& n : kNames)
      if (j.get<std::string>() == n.first) {
        *out = n.second;
        return true;
      }
  *error = where + ": expected one of forward, back, up, down, out, in";
  return false;
}

bool parse_vector(const json& j, const std::string& where, double out[3], std::string* error) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number()) {
    *error = where + ": expected [x, y, z]";
    return false;
  }
  for (int i = 0; i < 3; ++i) out[i] = j[size_t(i)].get<double>();
  return true;
}

bool parse_spec(const json& j, const std::string& where, JointPoseSpec* out, std::string* error) {
  if (!j.is_object()) {
    *error = where + ": expected an object";
    return false;
  }
  JointPoseSpec s;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    const std::string at = where + "." + key;
    const json& v = it.value();
    if (key == "match") continue;
    if (key == "flex") {
      if (!parse_param(v, kDeg, at, &s.flex, error)) return false;
    } else if (key == "side") {
      if (!parse_param(v, kDeg, at, &s.side, error)) return false;
    } else if (key == "twist") {
      if (!parse_param(v, kDeg, at, &s.twist, error)) return false;
    } else if (key == "toward") {
      if (!parse_direction(v, at, &s.flex_toward, error)) return false;
    } else if (key == "side_toward") {
      if (!parse_direction(v, at, &s.side_toward, error)) return false;
    } else if (key == "cone") {
      if (!v.is_number() || v.get<double>() < 0 || v.get<double>() > 180) {
        *error = at + ": expected an angle in [0, 180] degrees";
        return false;
      }
      s.cone_angle = v.get<double>() * kDeg;
    } else if (key == "fixed") {
      if (!v.is_boolean()) {
        *error = at + ": expected true or false";
        return false;
      }
      if (v.get<bool>()) s = JointPoseSpec();
    } else if (key == "bone_axis") {
      if (!parse_vector(v, at, s.bone_axis, error)) return false;
      s.explicit_axes = true;
    } else if (key == "flex_axis") {
      if (!parse_vector(v, at, s.flex_axis, error)) return false;
      s.explicit_axes = true;
    } else if (key == "translate" || key == "scale") {
      if (!v.is_object()) {
        *error = at + ": expected {\"x\": ..., \"y\": ..., \"z\": ...}";
        return false;
      }
      ParamDistribution* dst = key == "translate" ? s.translate : s.scale;
      for (auto a = v.begin(); a != v.end(); ++a) {
        const int axis = a.key() == "x" ? 0 : a.key() == "y" ? 1 : a.key() == "z" ? 2 : -1;
        if (axis < 0) {
          *error = at + ": unknown axis '" + a.key() + "'";
          return false;
        }
        if (!parse_param(a.value(), 1.0, at + "." + a.key(), &dst[axis], error)) return false;
        if (key == "scale" && dst[axis].lo <= 0) {
          *error = at + "." + a.key() + ": scale factors must be positive";
          return false;
        }
      }
    } else {
      *error = at + ": unknown field";
      return false;
    }
  }
  if (s.side.lo < -90 * kDeg - 1e-9 || s.side.hi > 90 * kDeg + 1e-9) {
    *error = where + ".side: must stay within [-90, 90] degrees";
    return false;
  }
  *out = s;
  return true;
}

}  // namespace

bool glob_match(const std::string& pattern, const std::string& text) {
  size_t p = 0, t = 0, star = std::string::npos, mark = 0;
  while (t < text.size()) {
    if (p < pattern.size() && (pattern[p] == '?' || pattern[p] == text[t])) {
      ++p;
      ++t;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      mark = t;
    } else if (star != std::string::npos) {
      p = star + 1;
      t = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

bool load_pose_config(const std::string& path, PoseConfig* out, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open the pose config";
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  json j = json::parse(ss.str(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    *error = path + ": not a JSON object";
    return false;
  }
  PoseConfig config;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    const json& v = it.value();
    std::string err;
    if (key == "source") {
      static const char* kSources[] = {"auto", "clips", "fitted", "table", "mixed"};
      bool ok = v.is_string();
      if (ok) {
        ok = false;
        for (const char* s : kSources) ok |= v.get<std::string>() == s;
      }
      if (!ok) {
        *error = path + ": source: expected auto, clips, fitted, table or mixed";
        return false;
      }
      config.source = v.get<std::string>();
    } else if (key == "clip_fraction") {
      if (!v.is_number() || v.get<double>() < 0 || v.get<double>() > 1) {
        *error = path + ": clip_fraction: expected a number in [0, 1]";
        return false;
      }
      config.clip_fraction = v.get<double>();
    } else if (key == "default") {
      if (!parse_spec(v, "default", &config.default_spec, &err)) {
        *error = path + ": " + err;
        return false;
      }
      config.has_default = true;
    } else if (key == "joints") {
      if (!v.is_array()) {
        *error = path + ": joints: expected an array";
        return false;
      }
      for (size_t i = 0; i < v.size(); ++i) {
        const std::string where = "joints[" + std::to_string(i) + "]";
        if (!v[i].is_object() || !v[i].contains("match") || !v[i]["match"].is_string()) {
          *error = path + ": " + where + ": needs a \"match\" pattern";
          return false;
        }
        PoseConfig::Entry e;
        e.pattern = v[i]["match"].get<std::string>();
        if (!parse_spec(v[i], where, &e.spec, &err)) {
          *error = path + ": " + err;
          return false;
        }
        config.entries.push_back(std::move(e));
      }
    } else {
      *error = path + ": unknown field '" + key + "'";
      return false;
    }
  }
  *out = std::move(config);
  return true;
}

size_t apply_pose_config(const PoseConfig& config, const Skeleton& skeleton, PoseModel* model) {
  size_t matched = 0;
  for (size_t n = 0; n < skeleton.nodes.size(); ++n) {
    if (!skeleton.is_joint(n)) continue;
    const std::string& name = skeleton.nodes[n].name;
    const size_t colon = name.rfind(':');
    const std::string tail = colon == std::string::npos ? name : name.substr(colon + 1);
    if (config.has_default) model->joints[n] = config.default_spec;
    bool any = false;
    for (const PoseConfig::Entry& e : config.entries) {
      const bool hit = glob_match(e.pattern, name) || (e.pattern.find(':') == std::string::npos && glob_match(e.pattern, tail));
      if (hit) {
        model->joints[n] = e.spec;
        any = true;
      }
    }
    matched += any;
  }
  return matched;
}

}  // namespace poselod
