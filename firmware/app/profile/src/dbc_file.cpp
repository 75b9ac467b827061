#include "vse/profile/dbc_file.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace vse::profile {

namespace {

constexpr std::uint32_t kExtendedBit = 0x80000000u;

// A statement ends at a newline outside quotes, so multi-line CM_ strings stay whole.
struct Statement {
  std::string_view text;
  int line;
};

class Statements {
 public:
  explicit Statements(std::string_view text) : text_(text) {}
  bool next(Statement& s) {
    while (pos_ < text_.size()) {
      const std::size_t begin = pos_;
      const int line = line_;
      bool quoted = false;
      while (pos_ < text_.size()) {
        const char c = text_[pos_];
        if (c == '\\' && quoted && pos_ + 1 < text_.size()) {
          if (text_[pos_ + 1] == '\n') ++line_;
          pos_ += 2;
          continue;
        }
        if (c == '"') quoted = !quoted;
        if (c == '\n') {
          ++line_;
          if (!quoted) break;
        }
        ++pos_;
      }
      s = {text_.substr(begin, pos_ - begin), line};
      if (pos_ < text_.size()) ++pos_;  // the newline
      if (s.text.find_first_not_of(" \t\r") != std::string_view::npos) return true;
    }
    return false;
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

// A cursor over one statement, for the few fixed shapes the parser reads.
class Cursor {
 public:
  explicit Cursor(std::string_view s) : s_(s) {}
  void skipSpace() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\r')) ++i_;
  }
  bool literal(char c) {
    skipSpace();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  bool word(std::string_view& out) {
    skipSpace();
    const std::size_t b = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_'))
      ++i_;
    out = s_.substr(b, i_ - b);
    return !out.empty();
  }
  template <typename N>
  bool number(N& out) {
    skipSpace();
    const char* b = s_.data() + i_;
    const char* e = s_.data() + s_.size();
    if constexpr (std::is_floating_point_v<N>) {
      if (b < e && *b == '+') ++b;  // from_chars takes no leading '+'
    }
    const auto [p, ec] = std::from_chars(b, e, out);
    if (ec != std::errc()) return false;
    i_ = static_cast<std::size_t>(p - s_.data());
    return true;
  }
  bool quoted(std::string_view& out) {
    skipSpace();
    if (i_ >= s_.size() || s_[i_] != '"') return false;
    const std::size_t b = ++i_;
    while (i_ < s_.size() && s_[i_] != '"') i_ += (s_[i_] == '\\' ? 2 : 1);
    if (i_ >= s_.size()) return false;
    out = s_.substr(b, i_ - b);
    ++i_;
    return true;
  }
  bool startsWith(std::string_view keyword) {
    skipSpace();
    if (s_.substr(i_, keyword.size()) != keyword) return false;
    const std::size_t after = i_ + keyword.size();
    if (after < s_.size() && s_[after] != ' ' && s_[after] != '\t' && s_[after] != ':')
      return false;
    i_ = after;
    return true;
  }

 private:
  std::string_view s_;
  std::size_t i_ = 0;
};

std::string where(const std::string& path, int line) {
  return path + ":" + std::to_string(line) + ": ";
}

bool parseMux(std::string_view token, std::int16_t& mux) {
  if (token == "M") {
    mux = can::kMultiplexor;
    return true;
  }
  if (token.size() < 2 || token[0] != 'm') return false;
  std::string_view digits = token.substr(1);
  if (digits.back() == 'M') digits.remove_suffix(1);  // extended multiplexing: treated as mN
  int value = 0;
  const auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec != std::errc() || p != digits.data() + digits.size() || value < 0 || value > 0x7FFF)
    return false;
  mux = static_cast<std::int16_t>(value);
  return true;
}

// SG_ name [M|mN] : start|length@order sign (factor,offset) [min|max] "unit" receivers
bool parseSignal(Cursor& c, DbcSignal& sig, std::string& why) {
  std::string_view name, token;
  if (!c.word(name)) return (why = "signal name expected"), false;
  sig.name = std::string(name);
  can::SignalDef& d = sig.def;
  d.mux = can::kNotMultiplexed;
  if (!c.literal(':')) {
    if (!c.word(token) || !parseMux(token, d.mux) || !c.literal(':'))
      return (why = "':' or a multiplexer indicator expected after the name"), false;
  }
  unsigned start = 0, length = 0;
  int order = 0;
  if (!c.number(start) || !c.literal('|') || !c.number(length) || !c.literal('@') ||
      !c.number(order) || (order != 0 && order != 1))
    return (why = "start|length@order expected"), false;
  if (c.literal('-')) {
    d.is_signed = true;
  } else if (c.literal('+')) {
    d.is_signed = false;
  } else {
    return (why = "'+' or '-' expected after the byte order"), false;
  }
  if (!c.literal('(') || !c.number(d.factor) || !c.literal(',') || !c.number(d.offset) ||
      !c.literal(')'))
    return (why = "(factor,offset) expected"), false;
  if (!c.literal('[') || !c.number(d.minimum) || !c.literal('|') || !c.number(d.maximum) ||
      !c.literal(']'))
    return (why = "[minimum|maximum] expected"), false;
  std::string_view unit;
  if (!c.quoted(unit)) return (why = "quoted unit expected"), false;
  sig.unit = std::string(unit);
  d.order = order == 1 ? can::ByteOrder::kIntel : can::ByteOrder::kMotorola;
  if (length < 1 || length > 64) return (why = "length outside 1..64"), false;
  if (start > 63) return (why = "bits beyond the 8 bytes of a classic CAN frame"), false;
  const unsigned last = d.order == can::ByteOrder::kIntel
                            ? start + length - 1
                            : (start / 8) * 8 + (7 - start % 8) + length - 1;
  if (last > 63) return (why = "bits beyond the 8 bytes of a classic CAN frame"), false;
  if (d.factor == 0.0 || !std::isfinite(d.factor) || !std::isfinite(d.offset))
    return (why = "factor 0 or not finite"), false;
  d.start_bit = static_cast<std::uint16_t>(start);
  d.length = static_cast<std::uint8_t>(length);
  if (isPlaceholderRange(d)) d.minimum = d.maximum = 0.0;
  return true;
}

}  // namespace

bool isPlaceholderRange(const can::SignalDef& s) {
  if (s.minimum != 0.0 || (s.factor == 1.0 && s.offset == 0.0)) return false;
  const double top =
      s.is_signed ? std::ldexp(1.0, s.length - 1) - 1.0 : std::ldexp(1.0, s.length) - 1.0;
  const double bottom = s.is_signed ? -std::ldexp(1.0, s.length - 1) : 0.0;
  const double reachable = std::max(top * s.factor, bottom * s.factor) + s.offset;
  return s.maximum > reachable + 0.5 * std::fabs(s.factor);
}

const DbcSignal* DbcMessage::signal(std::string_view n) const {
  for (const DbcSignal& s : signals) {
    if (s.name == n) return &s;
  }
  return nullptr;
}

const DbcMessage* DbcFile::message(std::string_view n) const {
  for (const DbcMessage& m : messages) {
    if (m.name == n) return &m;
  }
  return nullptr;
}

bool parseDbc(std::string_view text, const std::string& path, DbcFile& out, std::string& error) {
  out.messages.clear();
  Statements statements(text);
  Statement st;
  DbcMessage* current = nullptr;
  auto byRawId = [&](std::uint32_t raw) -> DbcMessage* {
    for (DbcMessage& m : out.messages) {
      if ((m.id | (m.extended ? kExtendedBit : 0u)) == raw) return &m;
    }
    return nullptr;
  };
  while (statements.next(st)) {
    Cursor c(st.text);
    if (c.startsWith("BO_")) {
      std::uint32_t raw = 0;
      unsigned dlc = 0;
      std::string_view name, sender;
      if (!c.number(raw) || !c.word(name) || !c.literal(':') || !c.number(dlc)) {
        error = where(path, st.line) + "malformed BO_ (expected 'BO_ id NAME: dlc sender')";
        return false;
      }
      c.word(sender);
      if (dlc > 8) {
        error = where(path, st.line) + "message " + std::string(name) + ": dlc " +
                std::to_string(dlc) + " (only classic CAN frames of up to 8 bytes)";
        return false;
      }
      DbcMessage m;
      m.name = std::string(name);
      m.extended = (raw & kExtendedBit) != 0;
      m.id = raw & ~kExtendedBit;
      m.dlc = static_cast<std::uint8_t>(dlc);
      m.line = st.line;
      out.messages.push_back(std::move(m));
      current = &out.messages.back();
      continue;
    }
    if (c.startsWith("SG_")) {
      if (current == nullptr) {
        error = where(path, st.line) + "SG_ outside a BO_";
        return false;
      }
      DbcSignal sig;
      sig.line = st.line;
      std::string why;
      if (!parseSignal(c, sig, why)) {
        error = where(path, st.line) + "malformed SG_ in " + current->name + ": " + why;
        return false;
      }
      current->signals.push_back(std::move(sig));
      continue;
    }
    current = nullptr;
    if (c.startsWith("BA_")) {
      std::string_view attribute;
      std::uint32_t raw = 0;
      double value = 0;
      if (c.quoted(attribute) && c.startsWith("BO_") && c.number(raw) && c.number(value)) {
        if (DbcMessage* m = byRawId(raw)) {
          if (attribute == "GenMsgCycleTime" && value >= 0 && value <= 65535) {
            m->cycle_ms = static_cast<std::uint16_t>(value);
          } else if (attribute == "E2EDataID" && value >= 0 && value <= 65535) {
            m->has_data_id = true;
            m->data_id = static_cast<std::uint16_t>(value);
          }
        }
      }
      continue;
    }
    if (c.startsWith("VAL_")) {
      std::uint32_t raw = 0;
      std::string_view signal_name, label;
      if (!c.number(raw) || !c.word(signal_name)) continue;
      DbcMessage* m = byRawId(raw);
      DbcSignal* sig = nullptr;
      if (m != nullptr) {
        for (DbcSignal& s : m->signals) {
          if (s.name == signal_name) sig = &s;
        }
      }
      std::int64_t value = 0;
      while (sig != nullptr && c.number(value) && c.quoted(label)) {
        if (label == "SNA") {
          sig->def.has_invalid = true;
          sig->def.invalid_raw = value;
        }
      }
      continue;
    }
    // Anything else (VERSION, NS_, BU_, CM_, BA_DEF_, VAL_TABLE_, SIG_VALTYPE_, ...): skipped.
  }
  // The views last: the vectors no longer move.
  for (DbcMessage& m : out.messages) {
    for (DbcSignal& s : m.signals) {
      s.def.name = s.name;
      s.def.unit = s.unit;
    }
  }
  return true;
}

bool readTextFile(const std::string& path, std::string& text, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = path + ": cannot read";
    return false;
  }
  std::stringstream s;
  s << in.rdbuf();
  text = s.str();
  return true;
}

bool loadDbc(const std::string& path, DbcFile& out, std::string& error) {
  std::string text;
  return readTextFile(path, text, error) && parseDbc(text, path, out, error);
}

}  // namespace vse::profile
