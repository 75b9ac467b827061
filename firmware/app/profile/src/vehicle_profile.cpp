#include "vse/profile/vehicle_profile.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "vse/model/vehicle_file.hpp"

namespace vse::profile {

namespace {

using app::Quantity;

struct Entry {
  int line;
  std::string_view key, value;
};

struct Section {
  std::string_view kind;  // "" for the lines before the first section
  std::string_view arg;   // the NAME of [message NAME]
  int line = 0;
  std::vector<Entry> entries;

  const Entry* find(std::string_view key) const {
    for (const Entry& e : entries) {
      if (e.key == key) return &e;
    }
    return nullptr;
  }
};

struct Unit {
  std::string_view name;
  double to_si;
};

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr Unit kAngleUnits[] = {{"deg", kDeg}, {"rad", 1.0}};
constexpr Unit kRateUnits[] = {{"deg/s", kDeg}, {"rad/s", 1.0}};
constexpr Unit kAccelUnits[] = {{"m/s^2", 1.0}, {"m/s2", 1.0}, {"g", model::kGravity}};
constexpr Unit kSpeedUnits[] = {{"km/h", 1.0 / 3.6}, {"m/s", 1.0}, {"mph", 0.44704}};

struct QuantitySpec {
  std::string_view section;
  Quantity quantity;
  std::string_view dimension;
  const Unit* units;
  int unit_count;
};

// Profile order is the protocol's message order: steering first, as in vse's own DBC.
constexpr QuantitySpec kQuantities[] = {
    {"steering_wheel_angle", Quantity::kSteeringWheelAngle, "an angle", kAngleUnits, 2},
    {"yaw_rate", Quantity::kYawRate, "an angular rate", kRateUnits, 2},
    {"lateral_accel", Quantity::kLateralAccel, "an acceleration", kAccelUnits, 3},
    {"longitudinal_accel", Quantity::kLongitudinalAccel, "an acceleration", kAccelUnits, 3},
    {"speed", Quantity::kSpeed, "a speed", kSpeedUnits, 3},
};

// The same line syntax as a vehicle file (its [vehicle] section is one).
using model::detail::trim;

bool toNumber(std::string_view s, double& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(v);
}

const Unit* findUnit(const Unit* units, int n, std::string_view name) {
  for (int i = 0; i < n; ++i) {
    if (units[i].name == name) return &units[i];
  }
  return nullptr;
}

// Any unit the profile knows, whatever its dimension (to compare with the DBC's unit string).
bool knownUnit(std::string_view name) {
  for (const QuantitySpec& q : kQuantities) {
    if (findUnit(q.units, q.unit_count, name) != nullptr) return true;
  }
  return false;
}

std::string unitList(const QuantitySpec& q) {
  std::string s;
  for (int i = 0; i < q.unit_count; ++i) s += (i ? ", " : "") + std::string(q.units[i].name);
  return s;
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& path, VehicleProfile& out, std::string& error)
      : text_(text), path_(path), out_(out), error_(error) {}

  bool run();

  bool fail(int line, const std::string& what) {
    error_ = path_ + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what;
    return false;
  }

 private:
  struct Term {
    const DbcSignal* signal;
    double weight;
  };

  bool split();
  bool header();
  bool quantity(const QuantitySpec& spec, const Section& s);
  bool terms(const Section& s, const Entry& e, const DbcMessage& m, std::vector<Term>& out);
  bool messages();
  bool vehicle();
  bool offsets();
  bool filter();
  const Section* section(std::string_view kind, std::string_view arg = {}) const {
    for (const Section& s : sections_) {
      if (s.kind == kind && s.arg == arg) return &s;
    }
    return nullptr;
  }
  bool onlyKeys(const Section& s, std::initializer_list<std::string_view> keys) {
    for (const Entry& e : s.entries) {
      bool known = false;
      for (std::string_view k : keys) known = known || e.key == k;
      if (!known)
        return fail(e.line, "unknown key '" + std::string(e.key) + "' in [" + std::string(s.kind) +
                                (s.arg.empty() ? "" : " " + std::string(s.arg)) + "]");
    }
    return true;
  }
  const Entry* required(const Section& s, std::string_view key, std::string_view form) {
    const Entry* e = s.find(key);
    if (e == nullptr)
      fail(s.line, "[" + std::string(s.kind) + "]: missing '" + std::string(key) + " = " +
                       std::string(form) + "'");
    return e;
  }

  std::string_view text_;
  const std::string& path_;
  VehicleProfile& out_;
  std::string& error_;
  std::vector<Section> sections_;
  std::vector<const DbcMessage*> used_;  // protocol message i comes from used_[i]
  std::vector<int> used_line_;           // the `message =` line that first named it
};

bool Parser::split() {
  sections_.push_back({});
  std::string_view rest = text_;
  int n = 0;
  while (!rest.empty()) {
    ++n;
    const std::size_t eol = rest.find('\n');
    std::string_view line = rest.substr(0, eol);
    rest.remove_prefix(eol == std::string_view::npos ? rest.size() : eol + 1);
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos)
      line = line.substr(0, hash);
    line = trim(line);
    if (line.empty()) continue;
    if (line.front() == '[') {
      if (line.back() != ']') return fail(n, "expected '[section]'");
      std::string_view inside = trim(line.substr(1, line.size() - 2));
      Section s;
      s.line = n;
      const std::size_t space = inside.find_first_of(" \t");
      s.kind = inside.substr(0, space);
      if (space != std::string_view::npos) s.arg = trim(inside.substr(space));
      if (section(s.kind, s.arg) != nullptr)
        return fail(n, "section [" + std::string(inside) + "] given twice");
      sections_.push_back(s);
      continue;
    }
    const std::size_t eq = line.find('=');
    if (eq == std::string_view::npos) return fail(n, "expected 'key = value' or '[section]'");
    Entry e{n, trim(line.substr(0, eq)), trim(line.substr(eq + 1))};
    if (e.key.empty() || e.value.empty()) return fail(n, "expected 'key = value'");
    if (sections_.back().find(e.key) != nullptr)
      return fail(n, "key '" + std::string(e.key) + "' given twice");
    sections_.back().entries.push_back(e);
  }
  return true;
}

bool Parser::header() {
  const Section& top = sections_.front();
  if (!onlyKeys(top, {"name", "dbc"})) return false;
  if (const Entry* e = top.find("name")) out_.name = std::string(e->value);
  const Entry* dbc = top.find("dbc");
  if (dbc == nullptr) return fail(1, "missing 'dbc = FILE' before the first section");
  std::filesystem::path p(std::string(dbc->value));
  if (p.is_relative()) p = std::filesystem::path(path_).parent_path() / p;
  out_.dbc_path = p.lexically_normal().string();
  std::string why;
  if (!loadDbc(out_.dbc_path, out_.dbc, why)) return fail(dbc->line, "dbc: " + why);
  return true;
}

// `signals = [k*]NAME (+|- [k*]NAME)*`: the quantity is the weighted sum of the signals.
bool Parser::terms(const Section& s, const Entry& e, const DbcMessage& m, std::vector<Term>& out) {
  std::string_view rest = e.value;
  double sign = 1.0;
  while (true) {
    rest = trim(rest);
    const std::size_t op = rest.find_first_of("+-", 1);
    std::string_view term = trim(rest.substr(0, op));
    double weight = sign;
    if (const std::size_t star = term.find('*'); star != std::string_view::npos) {
      double k = 0;
      if (!toNumber(trim(term.substr(0, star)), k))
        return fail(e.line, "[" + std::string(s.kind) + "]: '" + std::string(term) +
                                "': expected NUMBER*SIGNAL");
      weight *= k;
      term = trim(term.substr(star + 1));
    }
    const DbcSignal* sig = m.signal(term);
    if (sig == nullptr)
      return fail(e.line, "message " + m.name + " has no signal '" + std::string(term) + "' in " +
                              out_.dbc_path);
    if (sig->def.mux != can::kNotMultiplexed)
      return fail(e.line, "signal " + sig->name + " is multiplexed; inputs must not be");
    out.push_back({sig, weight});
    if (op == std::string_view::npos) return true;
    sign = rest[op] == '-' ? -1.0 : 1.0;
    rest = rest.substr(op + 1);
  }
}

bool Parser::quantity(const QuantitySpec& spec, const Section& s) {
  if (!onlyKeys(s, {"message", "signals", "unit", "sign", "max_rate"})) return false;
  const Entry* msg = required(s, "message", "NAME");
  const Entry* sigs = msg ? required(s, "signals", "SIGNAL [+ SIGNAL ...]") : nullptr;
  const Entry* unit = sigs ? required(s, "unit", unitList(spec)) : nullptr;
  const Entry* sign = unit ? required(s, "sign", "+1 or -1") : nullptr;
  if (sign == nullptr) return false;
  const DbcMessage* m = out_.dbc.message(msg->value);
  if (m == nullptr)
    return fail(msg->line, "message '" + std::string(msg->value) + "' is not in " + out_.dbc_path);
  std::vector<Term> found;
  if (!terms(s, *sigs, *m, found)) return false;
  const Unit* u = findUnit(spec.units, spec.unit_count, unit->value);
  if (u == nullptr)
    return fail(unit->line, "[" + std::string(s.kind) + "]: unit '" + std::string(unit->value) +
                                "' is not " + std::string(spec.dimension) + " unit (" +
                                unitList(spec) + ")");
  for (const Term& t : found) {
    if (knownUnit(t.signal->unit) && t.signal->unit != unit->value)
      return fail(unit->line, "[" + std::string(s.kind) + "]: unit '" + std::string(unit->value) +
                                  "', but the DBC gives " + t.signal->name + " in '" +
                                  t.signal->unit + "'");
  }
  double sgn = 0;
  if (sign->value == "+1" || sign->value == "+" || sign->value == "1") sgn = 1.0;
  if (sign->value == "-1" || sign->value == "-") sgn = -1.0;
  if (sgn == 0)
    return fail(sign->line, "[" + std::string(s.kind) + "]: sign '" + std::string(sign->value) +
                                "': expected +1 or -1");
  // `max_rate = R`: the quantity's rate check (vse/app/input_decoder.hpp), R in its unit per
  // second, 0 for none; without the key, the built-in limit stands.
  if (const Entry* rate = s.find("max_rate")) {
    double r = 0;
    if (!toNumber(rate->value, r) || !(r >= 0.0) || !std::isfinite(r))
      return fail(rate->line, "[" + std::string(s.kind) + "]: max_rate '" +
                                  std::string(rate->value) + "': expected a number >= 0 (" +
                                  std::string(unit->value) + " per second; 0: not checked)");
    out_.plausibility.max_rate[static_cast<int>(spec.quantity)] = r * u->to_si;
  }
  int message = -1;
  for (std::size_t i = 0; i < used_.size(); ++i) {
    if (used_[i] == m) message = static_cast<int>(i);
  }
  if (message < 0) {
    if (used_.size() >= static_cast<std::size_t>(app::kMaxInputMessages))
      return fail(msg->line,
                  "more than " + std::to_string(app::kMaxInputMessages) + " input messages");
    message = static_cast<int>(used_.size());
    used_.push_back(m);
    used_line_.push_back(msg->line);
    out_.protocol.message_count = static_cast<std::uint8_t>(used_.size());
    out_.protocol.messages[message] = {};
  }
  app::MessageBinding& b = out_.protocol.messages[message];
  for (const Term& t : found) {
    if (b.signal_count >= app::kMaxBindingsPerMessage)
      return fail(sigs->line, "more than " + std::to_string(app::kMaxBindingsPerMessage) +
                                  " signals from message " + m->name);
    const auto index = static_cast<std::uint8_t>(t.signal - m->signals.data());
    b.signals[b.signal_count++] = {spec.quantity, index, sgn * t.weight * u->to_si};
  }
  return true;
}

bool Parser::messages() {
  for (const Section& s : sections_) {
    if (s.kind != "message") continue;
    bool used = false;
    for (const DbcMessage* m : used_) used = used || m->name == s.arg;
    if (!used)
      return fail(s.line, "[message " + std::string(s.arg) + "]: no input uses this message");
    if (!onlyKeys(s, {"protection", "cycle_ms", "data_id"})) return false;
  }
  for (std::size_t i = 0; i < used_.size(); ++i) {
    const DbcMessage& m = *used_[i];
    const Section* s = section("message", m.name);
    std::vector<can::SignalDef>& defs = out_.signal_defs[i];
    defs.clear();
    for (const DbcSignal& sig : m.signals) defs.push_back(sig.def);
    can::MessageDef& d = out_.message_defs[i];
    d = {};
    d.name = m.name;
    d.id = m.id;
    d.extended = m.extended;
    d.dlc = m.dlc;
    d.cycle_ms = m.cycle_ms;
    d.protection = m.has_data_id ? can::Protection::kE2eP11 : can::Protection::kNone;
    d.data_id = m.data_id;
    d.signals = defs.data();
    d.signal_count = static_cast<std::uint8_t>(defs.size());
    if (s != nullptr) {
      if (const Entry* e = s->find("protection")) {
        if (e->value == "none") {
          d.protection = can::Protection::kNone;
        } else if (e->value == "toyota-checksum") {
          d.protection = can::Protection::kToyotaChecksum;
        } else if (e->value == "e2e-p11") {
          d.protection = can::Protection::kE2eP11;
        } else {
          return fail(e->line, "protection '" + std::string(e->value) +
                                   "': expected none, toyota-checksum or e2e-p11");
        }
      }
      double v = 0;
      if (const Entry* e = s->find("cycle_ms")) {
        if (!toNumber(e->value, v) || v < 1 || v > 10000 || v != std::floor(v))
          return fail(e->line, "cycle_ms '" + std::string(e->value) + "': expected 1..10000");
        d.cycle_ms = static_cast<std::uint16_t>(v);
      }
      if (const Entry* e = s->find("data_id")) {
        if (!toNumber(e->value, v) || v < 0 || v > 65535 || v != std::floor(v))
          return fail(e->line, "data_id '" + std::string(e->value) + "': expected 0..65535");
        d.data_id = static_cast<std::uint16_t>(v);
        if (s->find("protection") == nullptr) d.protection = can::Protection::kE2eP11;
      }
    }
    const int line = s != nullptr ? s->line : used_line_[i];
    if (d.cycle_ms == 0)
      return fail(line, "message " + m.name +
                            " has no GenMsgCycleTime in the DBC: give cycle_ms in a [message " +
                            m.name + "] section");
    if (d.protection == can::Protection::kE2eP11 && d.dlc < 2)
      return fail(line, "message " + m.name + ": E2E needs at least 2 bytes");
    if (d.protection == can::Protection::kToyotaChecksum && d.dlc < 1)
      return fail(line, "message " + m.name + ": a checksum needs at least 1 byte");
    out_.protocol.messages[i].message = &d;
  }
  return true;
}

bool Parser::vehicle() {
  const Section* s = section("vehicle");
  if (s == nullptr) return fail(0, "no [vehicle] section");
  // The vehicle parser reads the section's lines at their own line numbers: every other line
  // of the profile is blanked.
  std::string text;
  std::string_view rest = text_;
  for (int n = 1; !rest.empty(); ++n) {
    const std::size_t eol = rest.find('\n');
    const std::string_view line = rest.substr(0, eol);
    rest.remove_prefix(eol == std::string_view::npos ? rest.size() : eol + 1);
    bool inside = false;
    for (const Entry& e : s->entries) inside = inside || e.line == n;
    if (inside) text += line;
    text += '\n';
  }
  out_.vehicle = model::VehicleParams{};
  const model::VehicleFileResult r = model::parseVehicleFile(text, out_.vehicle);
  if (r.ok()) return true;
  return fail(r.line > 0 ? r.line : s->line, "[vehicle]: " + std::string(model::describe(r.error)) +
                                                 " '" + std::string(r.key) + "'");
}

bool Parser::offsets() {
  out_.offsets = app::OffsetConfig{};
  const Section* s = section("offsets");
  if (s == nullptr) return true;
  app::OffsetConfig& c = out_.offsets;
  struct Key {
    std::string_view name;
    double* value;
    double min, max;
  };
  const Key keys[] = {
      {"min_straight_speed", &c.min_straight_speed, 0.0, 100.0},
      {"max_kinematic_yaw_rate", &c.max_kinematic_yaw_rate, 0.0, 1.0},
      {"max_stationary_speed", &c.max_stationary_speed, 0.0, 5.0},
      {"settle_time", &c.settle_time, 0.0, 60.0},
      {"time_constant", &c.time_constant, 0.01, 3600.0},
      {"learned_after", &c.learned_after, 0.0, 3600.0},
      {"max_yaw_rate_offset", &c.max_yaw_rate_offset, 0.0, 1.0},
      {"max_lateral_accel_offset", &c.max_lateral_accel_offset, 0.0, 10.0},
      {"initial_yaw_rate", &c.initial_yaw_rate, -1.0, 1.0},
      {"initial_lateral_accel", &c.initial_lateral_accel, -10.0, 10.0},
  };
  for (const Entry& e : s->entries) {
    if (e.key == "enabled") {
      if (e.value != "yes" && e.value != "no")
        return fail(e.line,
                    "[offsets]: enabled '" + std::string(e.value) + "': expected yes or no");
      c.enabled = e.value == "yes";
      continue;
    }
    const Key* k = nullptr;
    for (const Key& candidate : keys) {
      if (candidate.name == e.key) k = &candidate;
    }
    if (k == nullptr) return fail(e.line, "unknown key '" + std::string(e.key) + "' in [offsets]");
    double v = 0;
    if (!toNumber(e.value, v) || v < k->min || v > k->max)
      return fail(e.line, "[offsets]: " + std::string(e.key) + " '" + std::string(e.value) +
                              "': expected a number in " + std::to_string(k->min) + ".." +
                              std::to_string(k->max));
    *k->value = v;
  }
  return true;
}

bool Parser::filter() {
  out_.tunables = {};
  const Section* s = section("filter");
  if (s == nullptr) return true;
  for (const Entry& e : s->entries) {
    const std::string_view option = estimator::TunableOptions::optionOfKey(e.key);
    if (option.empty()) {
      std::string keys;
      for (const auto& n : estimator::TunableOptions::kNames)
        keys += (keys.empty() ? "" : ", ") + std::string(n.key);
      return fail(e.line, "unknown key '" + std::string(e.key) + "' in [filter] (" + keys + ")");
    }
    if (const char* form = out_.tunables.parse(option, e.value))
      return fail(e.line, "[filter]: " + std::string(e.key) + " '" + std::string(e.value) +
                              "': expected " + form);
  }
  return true;
}

bool Parser::run() {
  if (!split() || !header()) return false;
  for (const Section& s : sections_) {
    if (s.kind.empty() || s.kind == "message" || s.kind == "vehicle" || s.kind == "offsets" ||
        s.kind == "filter")
      continue;
    bool known = false;
    for (const QuantitySpec& q : kQuantities) known = known || q.section == s.kind;
    if (!known)
      return fail(s.line, "unknown section [" + std::string(s.kind) +
                              "] (steering_wheel_angle, yaw_rate, lateral_accel, "
                              "longitudinal_accel, speed, message NAME, vehicle, offsets, filter)");
    if (!s.arg.empty()) return fail(s.line, "[" + std::string(s.kind) + "] takes no name");
  }
  out_.protocol = {};
  for (const QuantitySpec& q : kQuantities) {
    const Section* s = section(q.section);
    if (s == nullptr) return fail(0, "no [" + std::string(q.section) + "] section");
    if (!quantity(q, *s)) return false;
  }
  const int trigger = out_.protocol.messageOf(Quantity::kYawRate);
  out_.protocol.messages[trigger].triggers_step = true;
  return messages() && vehicle() && offsets() && filter();
}

}  // namespace

bool parseProfile(std::string_view text, const std::string& path, VehicleProfile& out,
                  std::string& error) {
  out.path = path;
  return Parser(text, path, out, error).run();
}

bool loadProfile(const std::string& path, VehicleProfile& out, std::string& error) {
  std::string text;
  return readTextFile(path, text, error) && parseProfile(text, path, out, error);
}

}  // namespace vse::profile
