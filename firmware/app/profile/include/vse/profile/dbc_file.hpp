// A DBC file read at start-up (a car's own DBC, named by its vehicle profile). The same subset
// as tools/dbc/dbc2cpp.py, which compiles vse's own DBC: BO_ and SG_ (Intel and Motorola, signed,
// factor/offset, ranges, multiplexing), the BO_ attributes GenMsgCycleTime and E2EDataID, and
// VAL_ entries named "SNA". Every other section (CM_, BA_DEF_, VAL_TABLE_, ...) is skipped,
// multi-line strings included. Start-up code: it allocates; the loop never calls it.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "vse/can/signal.hpp"

namespace vse::profile {

struct DbcSignal {
  std::string name;
  std::string unit;
  can::SignalDef def{};  // its name and unit views point at the strings above
  int line = 0;
};

struct DbcMessage {
  std::string name;
  std::uint32_t id = 0;
  bool extended = false;
  std::uint8_t dlc = 0;
  std::uint16_t cycle_ms = 0;
  bool has_data_id = false;
  std::uint16_t data_id = 0;
  std::vector<DbcSignal> signals;
  int line = 0;

  const DbcSignal* signal(std::string_view name) const;
};

struct DbcFile {
  std::vector<DbcMessage> messages;
  const DbcMessage* message(std::string_view name) const;
};

// Parses `text`; on failure returns false with "PATH:LINE: what" in `error`. `path` is only
// used in messages. The SignalDef views point into `out`, which must not be copied afterwards
// (move it, or keep it in place).
bool parseDbc(std::string_view text, const std::string& path, DbcFile& out, std::string& error);

// Reads and parses a file.
bool loadDbc(const std::string& path, DbcFile& out, std::string& error);

// The whole file as text; false with "PATH: cannot read" in `error`.
bool readTextFile(const std::string& path, std::string& text, std::string& error);

// A DBC range that is a placeholder, not a physical range: minimum 0 and a maximum that no raw
// value reaches, on a scaled signal (opendbc writes [0|65535] on 10-bit signals whose physical
// values are negative half the time). Such a range is not checked; tools/dbc/dbc2cpp.py applies
// the same rule.
bool isPlaceholderRange(const can::SignalDef& s);

}  // namespace vse::profile
