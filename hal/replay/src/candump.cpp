#include "vse/hal/candump.hpp"

#include <cstdio>
#include <limits>

namespace vse::hal {
namespace {

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool parseHex(std::string_view s, std::uint32_t& out) {
  if (s.empty() || s.size() > 8) return false;
  std::uint32_t v = 0;
  for (char c : s) {
    const int h = hexValue(c);
    if (h < 0) return false;
    v = (v << 4) | static_cast<std::uint32_t>(h);
  }
  out = v;
  return true;
}

// A Linux interface name: at most IFNAMSIZ - 1 (15) visible ASCII characters.
bool isInterfaceName(std::string_view s) {
  if (s.empty() || s.size() > 15) return false;
  for (char c : s) {
    if (c <= ' ' || c > '~') return false;
  }
  return true;
}

// "1436509052.249713" -> ns, digits only (no locale, no floating point).
bool parseTimestamp(std::string_view s, std::int64_t& ns) {
  const std::size_t dot = s.find('.');
  if (dot == std::string_view::npos || dot == 0 || dot + 1 == s.size() || s.size() - dot > 10) {
    return false;
  }
  std::int64_t sec = 0;
  for (char c : s.substr(0, dot)) {
    if (c < '0' || c > '9' || sec > 9'000'000'000) return false;
    sec = sec * 10 + (c - '0');
  }
  std::int64_t frac = 0;
  const std::string_view f = s.substr(dot + 1);
  for (char c : f) {
    if (c < '0' || c > '9') return false;
    frac = frac * 10 + (c - '0');
  }
  for (std::size_t i = f.size(); i < 9; ++i) frac *= 10;
  // Beyond 2^63 - 1 ns (the year 2262) the time does not fit: a damaged line, not a time.
  if (sec > (std::numeric_limits<std::int64_t>::max() - frac) / 1'000'000'000) return false;
  ns = sec * 1'000'000'000 + frac;
  return true;
}

}  // namespace

CandumpParse parseCandumpLine(std::string_view line, CandumpRecord& out) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r' || line.back() == ' ')) {
    line.remove_suffix(1);
  }
  std::size_t i = 0;
  while (i < line.size() && line[i] == ' ') ++i;
  line.remove_prefix(i);
  if (line.empty() || line[0] == '#') return CandumpParse::kBlank;
  if (line[0] != '(') return CandumpParse::kMalformed;
  const std::size_t close = line.find(')');
  if (close == std::string_view::npos) return CandumpParse::kMalformed;
  CandumpRecord r;
  if (!parseTimestamp(line.substr(1, close - 1), r.timestamp_ns)) return CandumpParse::kMalformed;
  std::string_view rest = line.substr(close + 1);
  if (rest.empty() || rest[0] != ' ') return CandumpParse::kMalformed;
  rest.remove_prefix(1);
  const std::size_t space = rest.find(' ');
  if (space == 0 || space == std::string_view::npos) return CandumpParse::kMalformed;
  r.interface = rest.substr(0, space);
  if (!isInterfaceName(r.interface)) return CandumpParse::kMalformed;
  const std::string_view frame = rest.substr(space + 1);
  const std::size_t hash = frame.find('#');
  if (hash == std::string_view::npos) return CandumpParse::kMalformed;
  const std::string_view id_text = frame.substr(0, hash);
  std::string_view data = frame.substr(hash + 1);
  if (!data.empty() && data[0] == '#') return CandumpParse::kCanFd;
  std::uint32_t id = 0;
  if ((id_text.size() != 3 && id_text.size() != 8) || !parseHex(id_text, id)) {
    return CandumpParse::kMalformed;
  }
  if (id_text.size() == 3) {
    if (id > 0x7FFu) return CandumpParse::kMalformed;
    r.frame.id = id;
  } else if ((id & kCanErrFlag) != 0) {
    r.frame.flags |= kFrameError;
    r.frame.id = id & 0x1FFFFFFFu;
  } else {
    r.frame.flags |= kFrameExtended;
    r.frame.id = id & 0x1FFFFFFFu;
  }
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
    r.frame.flags |= kFrameRemote;
    r.frame.len = 0;
    if (data.size() == 2 && data[1] >= '0' && data[1] <= '8') {
      r.frame.len = static_cast<std::uint8_t>(data[1] - '0');
    } else if (data.size() != 1) {
      return CandumpParse::kMalformed;
    }
    out = r;
    return CandumpParse::kOk;
  }
  if (data.size() % 2 != 0 || data.size() > 16) return CandumpParse::kMalformed;
  for (std::size_t b = 0; b < data.size() / 2; ++b) {
    const int hi = hexValue(data[2 * b]);
    const int lo = hexValue(data[2 * b + 1]);
    if (hi < 0 || lo < 0) return CandumpParse::kMalformed;
    r.frame.data[b] = static_cast<std::uint8_t>((hi << 4) | lo);
  }
  r.frame.len = static_cast<std::uint8_t>(data.size() / 2);
  out = r;
  return CandumpParse::kOk;
}

std::size_t formatCandumpLine(char* buf, std::size_t size, std::int64_t timestamp_ns,
                              std::string_view interface, const CanFrame& f) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  char id[9];
  std::uint32_t raw = f.id;
  int id_digits = 3;
  if (f.error()) {
    raw = (f.id & 0x1FFFFFFFu) | kCanErrFlag;
    id_digits = 8;
  } else if (f.extended()) {
    raw = f.id & 0x1FFFFFFFu;
    id_digits = 8;
  }
  for (int i = id_digits - 1; i >= 0; --i, raw >>= 4) id[i] = kHex[raw & 0xFu];
  id[id_digits] = '\0';
  char data[17];
  std::size_t n = 0;
  if (f.remote()) {
    data[n++] = 'R';
  } else {
    for (std::size_t b = 0; b < f.len && b < 8; ++b) {
      data[n++] = kHex[f.data[b] >> 4];
      data[n++] = kHex[f.data[b] & 0xFu];
    }
  }
  data[n] = '\0';
  const long long sec = timestamp_ns / 1'000'000'000;
  const long long usec = (timestamp_ns % 1'000'000'000) / 1000;
  const int len = std::snprintf(buf, size, "(%lld.%06lld) %.*s %s#%s", sec, usec,
                                static_cast<int>(interface.size()), interface.data(), id, data);
  return len < 0 || static_cast<std::size_t>(len) >= size ? 0 : static_cast<std::size_t>(len);
}

}  // namespace vse::hal
