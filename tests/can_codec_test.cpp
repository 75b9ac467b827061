// The CAN codec and E2E protection: every signal of the DBC round-trips at its extremes, Intel
// and Motorola layouts match hand-computed frames, out-of-range values are clamped and flagged
// (never wrapped), and the CRC and E2E vectors of NOTES section 8 pass.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <utility>
#include <vector>

#include "toyota-rav4/rav4_profile.hpp"
#include "vse/can/codec.hpp"
#include "vse/can/e2e.hpp"
#include "vse/can/static_encode.hpp"
#include "vse/protocol/vse_protocol.hpp"

namespace {

using vse::can::ByteOrder;
using vse::can::DecodeStatus;
using vse::can::SignalDef;

SignalDef makeSignal(std::uint16_t start, std::uint8_t length, ByteOrder order, bool is_signed,
                     double factor = 1.0, double offset = 0.0, double min = 0.0, double max = 0.0) {
  return {"s",    start,  length, order, is_signed,
          factor, offset, min,    max,   vse::can::kNotMultiplexed,
          false,  0,      ""};
}

TEST(CanCodec, EverySignalOfTheDbcRoundTripsAtItsExtremesAndMidpoint) {
  int checked = 0;
  for (const vse::can::MessageDef* m : vse::protocol::kAllMessages) {
    for (std::uint8_t i = 0; i < m->signal_count; ++i) {
      const SignalDef& s = m->signal(i);
      const double lo = s.hasRange() ? s.minimum : static_cast<double>(vse::can::rawMin(s));
      const double hi = s.hasRange() ? s.maximum : static_cast<double>(vse::can::rawMax(s));
      for (double v : {lo, hi, 0.5 * (lo + hi)}) {
        std::uint8_t data[8] = {0xA5, 0x5A, 0xFF, 0x00, 0x3C, 0xC3, 0x0F, 0xF0};
        std::uint8_t before[8];
        std::copy(data, data + 8, before);
        ASSERT_EQ(vse::can::encode(data, s, v), vse::can::kEncodeOk) << m->name << "." << s.name;
        const vse::can::Decoded d = vse::can::decode(data, s);
        EXPECT_EQ(d.status, DecodeStatus::kOk) << m->name << "." << s.name << " = " << v;
        EXPECT_NEAR(d.value, v, 0.5 * s.factor + 1e-12) << m->name << "." << s.name;
        // Bits outside the signal are untouched.
        std::uint8_t cleared[8];
        std::copy(data, data + 8, cleared);
        std::uint8_t cleared_before[8];
        std::copy(before, before + 8, cleared_before);
        vse::can::insertRaw(cleared, s, 0);
        vse::can::insertRaw(cleared_before, s, 0);
        for (int b = 0; b < 8; ++b) EXPECT_EQ(cleared[b], cleared_before[b]) << s.name;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 100);
}

// The compile-time encoder of the firmware's output frames gives the generic codec's bytes and
// flags for every signal: in range, between raw steps, at and beyond the limits, NaN and Inf.
template <const vse::can::MessageDef& M, std::uint8_t S>
int checkStaticEncoding() {
  const SignalDef& s = M.signal(S);
  const double lo = s.hasRange() ? s.minimum : static_cast<double>(vse::can::rawMin(s));
  const double hi = s.hasRange() ? s.maximum : static_cast<double>(vse::can::rawMax(s));
  const double inf = std::numeric_limits<double>::infinity();
  int checked = 0;
  for (double v : {lo, hi, 0.5 * (lo + hi), lo + 0.5 * s.factor, lo + 1.5 * s.factor,
                   hi - 0.49 * s.factor, lo - 1.0, hi + 1.0, -1e30, 1e30, inf, -inf,
                   std::numeric_limits<double>::quiet_NaN(), 0.0, -0.0}) {
    std::uint8_t generic[8] = {};
    const std::uint8_t generic_flags = vse::can::encode(generic, s, v);
    vse::can::PayloadWord w;
    const std::uint8_t flags = w.put<M, S>(v);
    std::uint8_t packed[8];
    w.store(packed);
    EXPECT_EQ(flags, generic_flags) << M.name << "." << s.name << " = " << v;
    for (int b = 0; b < 8; ++b) EXPECT_EQ(packed[b], generic[b]) << M.name << "." << s.name;
    // A float build's estimate: encoded as the double it equals.
    const float f = static_cast<float>(v);
    std::uint8_t generic_f[8] = {};
    const std::uint8_t generic_f_flags = vse::can::encode(generic_f, s, static_cast<double>(f));
    vse::can::PayloadWord wf;
    const std::uint8_t f_flags = wf.put<M, S>(f);
    EXPECT_EQ(f_flags, generic_f_flags) << M.name << "." << s.name << " = " << f << "f";
    wf.store(packed);
    for (int b = 0; b < 8; ++b) EXPECT_EQ(packed[b], generic_f[b]) << M.name << "." << s.name;
    ++checked;
  }
  // A counter or enumeration takes a whole number, encoded without floating point.
  if constexpr (s.factor == 1.0 && s.offset == 0.0) {
    for (std::uint32_t v :
         {0u, 1u, 2u, static_cast<std::uint32_t>(hi) - 1u, static_cast<std::uint32_t>(hi),
          static_cast<std::uint32_t>(hi) + 1u, 0xFFFFFFu, 0x1000000u, 0xFFFFFFFFu}) {
      std::uint8_t generic[8] = {};
      const std::uint8_t generic_flags = vse::can::encode(generic, s, static_cast<double>(v));
      vse::can::PayloadWord w;
      const std::uint8_t flags = w.put<M, S>(v);
      std::uint8_t packed[8];
      w.store(packed);
      EXPECT_EQ(flags, generic_flags) << M.name << "." << s.name << " = " << v << "u";
      for (int b = 0; b < 8; ++b) EXPECT_EQ(packed[b], generic[b]) << M.name << "." << s.name;
      ++checked;
    }
  }
  return checked;
}

template <const vse::can::MessageDef& M, std::size_t... I>
int checkStaticEncodingOfMessage(std::index_sequence<I...>) {
  return (checkStaticEncoding<M, static_cast<std::uint8_t>(I)>() + ...);
}

template <const vse::can::MessageDef& M>
int checkStaticEncodingOfMessage() {
  return checkStaticEncodingOfMessage<M>(std::make_index_sequence<M.signal_count>{});
}

TEST(CanCodec, CompileTimeEncodingOfTheOutputFramesMatchesTheGenericCodec) {
  namespace p = vse::protocol;
  int checked = 0;
  checked += checkStaticEncodingOfMessage<p::kVseVelocity>();
  checked += checkStaticEncodingOfMessage<p::kVseYawForce>();
  checked += checkStaticEncodingOfMessage<p::kVseSigma>();
  checked += checkStaticEncodingOfMessage<p::kVseStatus>();
  checked += checkStaticEncodingOfMessage<p::kVseDiag>();
  checked += checkStaticEncodingOfMessage<p::kVseOffsets>();
  EXPECT_GT(checked, 300);
}

// The single-precision shortcut of a Cortex-M4F (toRawSingle) either gives toRaw's raw value,
// with nothing clamped, or declines: over random values across and beyond each output signal's
// range, values a float rounding error from a half step, and the range's ends, each as a double
// (rounded to float for the shortcut) and as the float a float build's estimate would be. Run
// here on the host, where put() itself does not take the shortcut.
template <const vse::can::MessageDef& M, std::uint8_t S>
void checkSingleEncoding(std::uint64_t& accepted, std::uint64_t& in_range) {
  const SignalDef& s = M.signal(S);
  constexpr vse::can::SingleEncodeLimits single = vse::can::singleEncodeLimits(M.signal(S));
  if constexpr (!single.usable) {
    return;
  } else {
    const vse::can::EncodeLimits limits = vse::can::encodeLimits(s);
    std::uint64_t state = 0x9E3779B97F4A7C15ull ^ (std::uint64_t{M.id} << 8 | S);
    auto uniform = [&state] {  // xorshift64*: the same values on every platform
      state ^= state >> 12, state ^= state << 25, state ^= state >> 27;
      return static_cast<double>((state * 0x2545F4914F6CDD1Dull) >> 11) * 0x1.0p-53;
    };
    const double lo =
        s.hasRange() ? s.minimum : static_cast<double>(vse::can::rawMin(s)) * s.factor;
    const double hi =
        s.hasRange() ? s.maximum : static_cast<double>(vse::can::rawMax(s)) * s.factor;
    auto check_one = [&](double v, bool count) {
      std::int64_t expected = 0;
      const std::uint8_t flags = vse::can::toRaw(limits, v, expected);
      std::int64_t raw = -1;
      if (vse::can::toRawSingle(single, static_cast<float>(v), raw)) {
        ASSERT_EQ(flags, vse::can::kEncodeOk) << M.name << "." << s.name << " = " << v;
        ASSERT_EQ(raw, expected) << M.name << "." << s.name << " = " << v;
        accepted += count;
      }
      in_range += count;
    };
    auto check = [&](double v, bool count) {
      check_one(v, count);
      check_one(static_cast<double>(static_cast<float>(v)), false);
    };
    for (int i = 0; i < 200000; ++i) {
      const double v = lo + (hi - lo) * uniform();
      check(v, true);
      check(lo + (hi - lo) * (1.2 * uniform() - 0.1), false);
      // A half step, moved by up to 2e-6 relative (some 30 float rounding errors) either way.
      const double half = (std::floor(v / s.factor) + 0.5) * s.factor;
      check(half * (1.0 + (uniform() - 0.5) * 4e-6), false);
      check(std::nextafter(half, 0.0), false);
      check(half, false);
    }
    for (double v :
         {lo, hi, std::nextafter(lo, -1e300), std::nextafter(lo, 1e300), std::nextafter(hi, -1e300),
          std::nextafter(hi, 1e300), 0.0, -0.0, 1e-300, -1e-300, 1e-40, -1e-40, 1e300, -1e300,
          std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::quiet_NaN()}) {
      check(v, false);
    }
  }
}

template <const vse::can::MessageDef& M, std::size_t... I>
void checkSingleEncodingOfMessage(std::uint64_t& accepted, std::uint64_t& in_range,
                                  std::index_sequence<I...>) {
  (checkSingleEncoding<M, static_cast<std::uint8_t>(I)>(accepted, in_range), ...);
}

// One test per output message, so that ctest runs them side by side: under qemu-user the whole
// sweep took 75 s (armhf) and was the last test to finish.
template <const vse::can::MessageDef& M>
void expectSingleEncodingOfMessage() {
  std::uint64_t accepted = 0;
  std::uint64_t in_range = 0;
  checkSingleEncodingOfMessage<M>(accepted, in_range, std::make_index_sequence<M.signal_count>{});
  // Every scaled signal takes part (the CRC, counters and enumerations may too).
  std::uint64_t scaled = 0;
  for (std::uint8_t i = 0; i < M.signal_count; ++i) {
    scaled += M.signal(i).factor != 1.0 || M.signal(i).offset != 0.0;
  }
  EXPECT_GT(scaled, 0u) << M.name;
  EXPECT_GE(in_range, scaled * 200000u) << M.name;
  // The shortcut is what almost every value takes: the rest pays for double in software.
  EXPECT_GT(static_cast<double>(accepted), 0.99 * static_cast<double>(in_range)) << M.name;
  std::printf("%.*s: single-precision encoding took %.4f %% of in-range values\n",
              static_cast<int>(M.name.size()), M.name.data(),
              100.0 * static_cast<double>(accepted) / static_cast<double>(in_range));
}

TEST(CanCodec, SinglePrecisionEncodingGivesTheDoubleResultOrDeclinesVelocity) {
  expectSingleEncodingOfMessage<vse::protocol::kVseVelocity>();
}
TEST(CanCodec, SinglePrecisionEncodingGivesTheDoubleResultOrDeclinesYawForce) {
  expectSingleEncodingOfMessage<vse::protocol::kVseYawForce>();
}
TEST(CanCodec, SinglePrecisionEncodingGivesTheDoubleResultOrDeclinesSigma) {
  expectSingleEncodingOfMessage<vse::protocol::kVseSigma>();
}
TEST(CanCodec, SinglePrecisionEncodingGivesTheDoubleResultOrDeclinesStatus) {
  expectSingleEncodingOfMessage<vse::protocol::kVseStatus>();
}
TEST(CanCodec, SinglePrecisionEncodingGivesTheDoubleResultOrDeclinesOffsets) {
  expectSingleEncodingOfMessage<vse::protocol::kVseOffsets>();
}

// decodeSingle's verdict is decode()'s, and its value decode()'s within float's rounding, for
// `s` at raw values within 4 and up to 1,000 steps of its range's ends and raw limits, its SNA
// value, and
// 4,000 raw values spread over its raw range. Returns how many were compared.
int checkSingleDecoding(const SignalDef& s, std::uint64_t& seed) {
  const auto raw_min = static_cast<double>(vse::can::rawMin(s));
  const auto raw_max = static_cast<double>(vse::can::rawMax(s));
  std::vector<std::int64_t> raws;
  const auto near = [&](double centre) {
    const double c = std::nearbyint(centre);
    // Within 4 steps, and as far as a float's spacing at a 32-bit raw value (256 steps).
    for (const double k : {-1000., -256., -128., -100., -64., -16., -4.,  -3.,  -2.,  -1.,  0.,
                           1.,     2.,    3.,    4.,    16.,  64.,  100., 128., 256., 1000.}) {
      const double r = c + k;
      if (r >= raw_min && r <= raw_max) raws.push_back(static_cast<std::int64_t>(r));
    }
  };
  near(raw_min);
  near(raw_max);
  if (s.hasRange()) {
    near((s.minimum - s.offset) / s.factor);
    near((s.maximum - s.offset) / s.factor);
  }
  if (s.has_invalid) raws.push_back(s.invalid_raw);
  for (int i = 0; i < 4000; ++i) {
    seed = seed * 6364136223846793005u + 1442695040888963407u;
    raws.push_back(vse::can::rawToInteger(s, (seed >> 11) & vse::can::detail::mask(s.length)));
  }
  for (const std::int64_t raw : raws) {
    std::uint8_t data[8] = {};
    vse::can::insertRaw(data, s,
                        static_cast<std::uint64_t>(raw) & vse::can::detail::mask(s.length));
    const vse::can::Decoded d = vse::can::decode(data, s);
    const vse::can::DecodedSingle f = vse::can::decodeSingle(data, s);
    EXPECT_EQ(f.status, d.status) << s.name << " raw " << raw;
    if (d.status == DecodeStatus::kNotAvailable) {
      EXPECT_TRUE(std::isnan(f.value)) << s.name;
    } else {
      const double bound =
          0x1p-21 * (std::fabs(static_cast<double>(raw) * s.factor) + std::fabs(s.offset));
      EXPECT_LE(std::fabs(static_cast<double>(f.value) - d.value), bound)
          << s.name << " raw " << raw;
    }
  }
  return static_cast<int>(raws.size());
}

TEST(CanCodec, SinglePrecisionDecodingGivesTheDoubleVerdict) {
  std::uint64_t seed = 1;
  int compared = 0;
  for (const vse::can::MessageDef* m : vse::protocol::kAllMessages) {
    for (std::uint8_t i = 0; i < m->signal_count; ++i)
      compared += checkSingleDecoding(m->signal(i), seed);
  }
  namespace rav4 = vse::profiles::toyota_rav4;
  for (const vse::can::MessageDef* m :
       {&rav4::kSteerAngleSensor, &rav4::kKinematics, &rav4::kSpeed}) {
    for (std::uint8_t i = 0; i < m->signal_count; ++i)
      compared += checkSingleDecoding(m->signal(i), seed);
  }
  // Where float cannot tell: 2^25 + 2 is out of a range ending at 2^25 + 1, and both round to
  // 2^25 in float; with a factor of 1.000000053e-6, float 5.6e-8 below it, raw 2,999,999,842
  // is 3,000.0000003, out of a range ending at 3,000, and float makes it 2,999.99976, inside;
  // a limit off the raw grid; an offset much larger than a step; a negative factor.
  const SignalDef wide = makeSignal(0, 32, ByteOrder::kIntel, false, 1.0, 0.0, 0.0, 33554433.0);
  const SignalDef off_grid = makeSignal(0, 16, ByteOrder::kIntel, true, 0.01, 0.0, -1.005, 1.005);
  const SignalDef offset =
      makeSignal(8, 12, ByteOrder::kMotorola, false, 0.05, -1000.0, -1000.0, -900.0);
  const SignalDef negative = makeSignal(0, 32, ByteOrder::kIntel, true, -1e-4, 3.0, -5.0, 5.0);
  const SignalDef fine =
      makeSignal(0, 32, ByteOrder::kIntel, false, 1.000000053e-6, 0.0, 0.0, 3000.0);
  for (const SignalDef& s : {wide, fine, off_grid, offset, negative})
    compared += checkSingleDecoding(s, seed);
  std::uint8_t data[8] = {};
  vse::can::insertRaw(data, wide, 33554434u);
  EXPECT_EQ(vse::can::decodeSingle(data, wide).status, DecodeStatus::kOutOfRange);
  EXPECT_GT(compared, 80 * 4000);  // 82 signals
}

TEST(CanCodec, IntelLayoutMatchesAHandComputedFrame) {
  // 12-bit unsigned at bit 4, Intel: value 0xABC -> byte0 high nibble C, byte1 AB.
  const SignalDef s = makeSignal(4, 12, ByteOrder::kIntel, false);
  std::uint8_t data[8] = {};
  vse::can::encode(data, s, 0xABC);
  const std::uint8_t expected[8] = {0xC0, 0xAB, 0, 0, 0, 0, 0, 0};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(data[i], expected[i]) << i;
  // Signed 16-bit Intel at bit 16 (the IMU yaw rate): -1 -> FF FF, -300 deg/s at 0.01.
  const SignalDef yaw = vse::protocol::kVseImu.signal(vse::protocol::vse_imu::kYawRate);
  std::uint8_t imu[8] = {};
  vse::can::encode(imu, yaw, -300.0);  // raw -30000 = 0x8AD0
  EXPECT_EQ(imu[2], 0xD0);
  EXPECT_EQ(imu[3], 0x8A);
  EXPECT_DOUBLE_EQ(vse::can::decode(imu, yaw).value, -300.0);
}

TEST(CanCodec, MotorolaLayoutMatchesHandComputedFrames) {
  // The steering angle: Motorola, start (MSB) bit 23, 16 bits -> bytes 2 (MSB) and 3.
  const SignalDef swa =
      vse::protocol::kVseSteering.signal(vse::protocol::vse_steering::kSteeringWheelAngle);
  std::uint8_t data[8] = {};
  vse::can::encode(data, swa, 100.0);  // raw 2000 = 0x07D0
  EXPECT_EQ(data[2], 0x07);
  EXPECT_EQ(data[3], 0xD0);
  vse::can::encode(data, swa, -0.05);  // raw -1 = 0xFFFF
  EXPECT_EQ(data[2], 0xFF);
  EXPECT_EQ(data[3], 0xFF);
  // A 12-bit Motorola signal that starts mid-byte, like the RAV4's STEER_ANGLE (3|12@0-):
  // MSB at byte 0 bit 3, so byte 0 low nibble holds bits 11..8 and byte 1 bits 7..0.
  const SignalDef s = makeSignal(3, 12, ByteOrder::kMotorola, true);
  std::uint8_t f[8] = {0xF0, 0, 0, 0, 0, 0, 0, 0};
  vse::can::encode(f, s, 0x123);
  EXPECT_EQ(f[0], 0xF1);
  EXPECT_EQ(f[1], 0x23);
  std::uint8_t neg[8] = {0x0F, 0xFE, 0, 0, 0, 0, 0, 0};  // 0xFFE = -2
  EXPECT_DOUBLE_EQ(vse::can::decode(neg, s).value, -2.0);
  // A 10-bit Motorola signal crossing a byte boundary from bit 1 (the RAV4's YAW_RATE 1|10@0+):
  // bits 9..8 in byte 0 bits 1..0, bits 7..0 in byte 1.
  const SignalDef y = makeSignal(1, 10, ByteOrder::kMotorola, false);
  std::uint8_t g[8] = {};
  vse::can::encode(g, y, 0x2AB);
  EXPECT_EQ(g[0], 0x02);
  EXPECT_EQ(g[1], 0xAB);
}

TEST(CanCodec, SixtyFourBitSignalsAndSingleBits) {
  const SignalDef all = makeSignal(0, 64, ByteOrder::kIntel, false);
  std::uint8_t data[8] = {};
  vse::can::insertRaw(data, all, 0x0123456789ABCDEFull);
  EXPECT_EQ(vse::can::extractRaw(data, all), 0x0123456789ABCDEFull);
  EXPECT_EQ(data[0], 0xEF);
  const SignalDef bit = makeSignal(63, 1, ByteOrder::kIntel, false);
  std::uint8_t one[8] = {};
  vse::can::encode(one, bit, 1.0);
  EXPECT_EQ(one[7], 0x80);
}

TEST(CanCodec, OutOfRangeIsClampedAndFlaggedNeverWrapped) {
  const SignalDef vy = vse::protocol::kVseVelocity.signal(vse::protocol::vse_velocity::kVy);
  std::uint8_t data[8] = {};
  EXPECT_EQ(vse::can::encode(data, vy, 1e6), vse::can::kEncodeClamped);
  EXPECT_DOUBLE_EQ(vse::can::decode(data, vy).value, vy.maximum);
  EXPECT_EQ(vse::can::encode(data, vy, -1e6), vse::can::kEncodeClamped);
  EXPECT_DOUBLE_EQ(vse::can::decode(data, vy).value, vy.minimum);
  // A signal with no DBC range clamps at its raw limits.
  const SignalDef u8 = makeSignal(8, 8, ByteOrder::kIntel, false);
  EXPECT_EQ(vse::can::encode(data, u8, 300.0), vse::can::kEncodeClamped);
  EXPECT_EQ(data[1], 0xFF);
  EXPECT_EQ(vse::can::encode(data, u8, -5.0), vse::can::kEncodeClamped);
  EXPECT_EQ(data[1], 0x00);
}

TEST(CanCodec, NotANumberGoesOutAsTheSnaValueAndDecodesAsNotAvailable) {
  const SignalDef yaw = vse::protocol::kVseImu.signal(vse::protocol::vse_imu::kYawRate);
  std::uint8_t data[8] = {};
  EXPECT_EQ(vse::can::encode(data, yaw, std::numeric_limits<double>::quiet_NaN()),
            vse::can::kEncodeNotFinite);
  const vse::can::Decoded d = vse::can::decode(data, yaw);
  EXPECT_EQ(d.status, DecodeStatus::kNotAvailable);
  EXPECT_TRUE(std::isnan(d.value));
  // A raw value inside the raw range but outside the DBC range decodes as out of range.
  vse::can::insertRaw(data, yaw, static_cast<std::uint64_t>(31000));  // 310 deg/s > 300
  EXPECT_EQ(vse::can::decode(data, yaw).status, DecodeStatus::kOutOfRange);
}

TEST(Crc8, CheckValuesOfTheJ1850PolynomialVariants) {
  const std::uint8_t text[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  // SAE J1850 proper: init 0xFF, xorout 0xFF -> 0x4B; E2E Profile 11's effective form -> 0x37.
  EXPECT_EQ(vse::can::crc8J1850(text, 9, 0xFF) ^ 0xFF, 0x4B);
  EXPECT_EQ(vse::can::crc8J1850(text, 9, 0x00), 0x37);
}

// The E2E CRC (data id low byte, high byte, then the payload after the CRC byte; unrolled for
// 8-byte frames) equals the plain CRC-8 of those bytes, at every length and for varied data.
TEST(E2eProfile11, CrcEqualsTheCrcOfDataIdAndPayloadAtEveryLength) {
  std::uint32_t state = 12345u;
  auto next = [&state] {
    state = state * 1664525u + 1013904223u;
    return static_cast<std::uint8_t>(state >> 24);
  };
  for (int trial = 0; trial < 200; ++trial) {
    const auto data_id = static_cast<std::uint16_t>(next() | (next() << 8));
    std::uint8_t frame[8];
    for (std::uint8_t& b : frame) b = next();
    for (std::size_t len = 1; len <= 8; ++len) {
      std::uint8_t bytes[9] = {static_cast<std::uint8_t>(data_id & 0xFFu),
                               static_cast<std::uint8_t>(data_id >> 8)};
      for (std::size_t i = 1; i < len; ++i) bytes[1 + i] = frame[i];
      EXPECT_EQ(vse::can::e2eCrc(data_id, frame, len), vse::can::crc8J1850(bytes, len + 1, 0x00))
          << "data id " << data_id << ", length " << len;
    }
  }
}

TEST(E2eProfile11, VectorsFromTheNotes) {
  std::uint8_t f0[8] = {};
  vse::can::e2eProtect(0x123, 0, f0, 8);
  const std::uint8_t e0[8] = {0xCC, 0x00, 0, 0, 0, 0, 0, 0};
  std::uint8_t f1[8] = {};
  vse::can::e2eProtect(0x123, 1, f1, 8);
  const std::uint8_t e1[8] = {0x91, 0x01, 0, 0, 0, 0, 0, 0};
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(f0[i], e0[i]) << i;
    EXPECT_EQ(f1[i], e1[i]) << i;
  }
}

class E2eReceiverTest : public ::testing::Test {
 protected:
  static constexpr std::uint16_t kId = 0x1101;
  vse::can::E2eStatus receive(std::uint8_t counter, bool corrupt = false, std::size_t len = 8) {
    std::uint8_t f[8] = {0, 0, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66};
    vse::can::e2eProtect(kId, counter, f, 8);
    if (corrupt) f[5] ^= 0x01;
    last_ = rx_.check(kId, f, len, 8);
    return last_.status;
  }
  vse::can::E2eReceiver rx_{3};
  vse::can::E2eReceiver::Result last_{};
};

TEST_F(E2eReceiverTest, ClassifiesEveryCase) {
  using S = vse::can::E2eStatus;
  EXPECT_EQ(receive(5), S::kOk);  // first frame: synchronises
  EXPECT_EQ(receive(6), S::kOk);
  EXPECT_EQ(receive(6), S::kRepeated);
  EXPECT_EQ(receive(8), S::kOkSomeLost);
  EXPECT_EQ(last_.lost, 1);
  EXPECT_EQ(receive(11), S::kOkSomeLost);  // delta 3 = max_delta: 2 lost, still OK
  EXPECT_EQ(last_.lost, 2);
  EXPECT_EQ(receive(0), S::kWrongSequence);  // 11 -> 0 is a jump of 4 (mod 15)
  EXPECT_EQ(receive(1), S::kOk);             // resynchronised on the wrong-sequence frame
  EXPECT_EQ(receive(13), S::kWrongSequence);
  EXPECT_EQ(receive(14), S::kOk);
  EXPECT_EQ(receive(0), S::kOk);  // 14 -> 0 is the wrap, consecutive
  EXPECT_EQ(receive(1, true), S::kError);
  EXPECT_EQ(receive(1, false, 7), S::kError);
  EXPECT_EQ(receive(1), S::kOk);      // errors do not move the counter
  EXPECT_EQ(receive(15), S::kError);  // 15 is not a valid counter value
}

TEST(E2eProfile11, WrongDataIdIsAnError) {
  std::uint8_t f[8] = {};
  vse::can::e2eProtect(0x1100, 0, f, 8);
  vse::can::E2eReceiver rx;
  EXPECT_EQ(rx.check(0x1101, f, 8, 8).status, vse::can::E2eStatus::kError);
  EXPECT_EQ(rx.check(0x1100, f, 8, 8).status, vse::can::E2eStatus::kOk);
}

}  // namespace
