#include "satsim/devices/serial_frame.h"

#include <cstring>

namespace satsim::devices::serial_frame {

namespace {
template <class T>
void Put(std::vector<uint8_t>& out, T v) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));   // the build targets little-endian hosts (x86-64, aarch64)
  out.insert(out.end(), b, b + sizeof(T));
}
template <class T>
T Get(const std::vector<uint8_t>& in, size_t at) {
  T v;
  std::memcpy(&v, in.data() + at, sizeof(T));
  return v;
}
}  // namespace

uint16_t Crc16Ccitt(const uint8_t* data, size_t n) {
  uint16_t crc = 0xFFFF;
  for (size_t i = 0; i < n; ++i) {
    crc ^= static_cast<uint16_t>(data[i]) << 8;
    for (int k = 0; k < 8; ++k) crc = (crc & 0x8000) ? static_cast<uint16_t>((crc << 1) ^ 0x1021) : static_cast<uint16_t>(crc << 1);
  }
  return crc;
}

std::vector<uint8_t> Encode(const Frame& f) {
  std::vector<uint8_t> out = {kSync0, kSync1, f.type, static_cast<uint8_t>(f.payload.size())};
  out.insert(out.end(), f.payload.begin(), f.payload.end());
  Put<uint16_t>(out, Crc16Ccitt(out.data() + 2, out.size() - 2));
  return out;
}

void Decoder::Feed(const uint8_t* data, size_t n) { buf_.insert(buf_.end(), data, data + n); }

std::optional<Frame> Decoder::Next() {
  while (true) {
    while (!buf_.empty() && buf_.front() != kSync0) {
      buf_.pop_front();
      ++skipped_;
    }
    if (buf_.size() < 4) return std::nullopt;
    if (buf_[1] != kSync1) {
      buf_.pop_front();
      ++skipped_;
      continue;
    }
    const size_t len = buf_[3];
    if (buf_.size() < 4 + len + 2) return std::nullopt;
    std::vector<uint8_t> body(buf_.begin() + 2, buf_.begin() + 4 + len);
    const uint16_t crc = static_cast<uint16_t>(buf_[4 + len] | (buf_[5 + len] << 8));
    if (crc != Crc16Ccitt(body.data(), body.size())) {
      ++crc_errors_;
      buf_.pop_front();   // resynchronise from the next byte
      continue;
    }
    buf_.erase(buf_.begin(), buf_.begin() + 4 + len + 2);
    Frame f;
    f.type = body[0];
    f.payload.assign(body.begin() + 2, body.end());
    return f;
  }
}

Frame EncodeStimulus(const Stimulus& s) {
  Frame f{kStimulus, {}};
  Put(f.payload, s.seq);
  Put(f.payload, s.sim_time_ns);
  for (int i = 0; i < 3; ++i) Put(f.payload, s.b_B[i]);
  return f;
}

std::optional<Stimulus> DecodeStimulus(const Frame& f) {
  if (f.type != kStimulus || f.payload.size() != 36) return std::nullopt;
  Stimulus s;
  s.seq = Get<uint32_t>(f.payload, 0);
  s.sim_time_ns = Get<int64_t>(f.payload, 4);
  for (int i = 0; i < 3; ++i) s.b_B[i] = Get<double>(f.payload, 12 + 8 * i);
  return s;
}

Frame EncodeMeasurement(const Measurement& m) {
  Frame f{kMeasurement, {}};
  Put(f.payload, m.seq);
  for (int i = 0; i < 3; ++i) Put(f.payload, m.counts[i]);
  Put(f.payload, m.status);
  return f;
}

std::optional<Measurement> DecodeMeasurement(const Frame& f) {
  if (f.type != kMeasurement || f.payload.size() != 17) return std::nullopt;
  Measurement m;
  m.seq = Get<uint32_t>(f.payload, 0);
  for (int i = 0; i < 3; ++i) m.counts[i] = Get<int32_t>(f.payload, 4 + 4 * i);
  m.status = Get<uint8_t>(f.payload, 16);
  return m;
}

}  // namespace satsim::devices::serial_frame
