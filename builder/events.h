// Sweep events of Wald & Havran (2006), packed in one 64-bit key so that sorting the keys sorts
// by (position, type, triangle) — a total order, so every sort and merge is deterministic.
#pragma once

#include <bit>
#include <cstdint>

namespace kdt::builder {

// At equal positions ends come first, then planar events, then starts (Wald & Havran).
enum class EventType : uint32_t { kEnd = 0, kPlanar = 1, kStart = 2 };

inline constexpr uint32_t kMaxLocalIndex = (1u << 30) - 1;

// Float <-> unsigned with the same order (negative floats reversed); -0 is folded into +0.
inline uint32_t order_bits(float f) {
  if (f == 0.0f) f = 0.0f;
  const uint32_t b = std::bit_cast<uint32_t>(f);
  return (b & 0x80000000u) ? ~b : (b | 0x80000000u);
}
inline float from_order_bits(uint32_t u) {
  return std::bit_cast<float>((u & 0x80000000u) ? (u & 0x7fffffffu) : ~u);
}

// Key: [position:32][type:2][triangle index local to the node:30].
inline uint64_t make_event(float pos, EventType type, uint32_t local) {
  return (uint64_t(order_bits(pos)) << 32) | (uint64_t(type) << 30) | local;
}
inline uint32_t event_pos_bits(uint64_t e) { return uint32_t(e >> 32); }
inline float event_pos(uint64_t e) { return from_order_bits(uint32_t(e >> 32)); }
inline EventType event_type(uint64_t e) { return EventType((uint32_t(e) >> 30) & 3u); }
inline uint32_t event_local(uint64_t e) { return uint32_t(e) & kMaxLocalIndex; }
inline uint64_t with_local(uint64_t e, uint32_t local) {
  return (e & ~uint64_t(kMaxLocalIndex)) | local;
}

// The events of a triangle whose bounds on one axis are [LO, HI], local index LOCAL, into OUT:
// a planar event (LO = HI) or a start and an end. Returns how many.
inline int events_of(float lo, float hi, uint32_t local, uint64_t* out) {
  if (lo == hi) {
    out[0] = make_event(lo, EventType::kPlanar, local);
    return 1;
  }
  out[0] = make_event(lo, EventType::kStart, local);
  out[1] = make_event(hi, EventType::kEnd, local);
  return 2;
}

}  // namespace kdt::builder
