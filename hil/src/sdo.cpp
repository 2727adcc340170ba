// hil/src/sdo.cpp: SDO server and client (CiA 301 7.2.4.3).
//   download initiate: 0x23|(4-n)<<2 expedited, 0x21 segmented (+ size); response 0x60
//   download segment:  t<<4 | (7-n)<<1 | c;  response 0x20 | t<<4
//   upload initiate:   0x40; response 0x43|(4-n)<<2 expedited, 0x41 segmented (+ size)
//   upload segment:    0x60 | t<<4;  response t<<4 | (7-n)<<1 | c
//   abort:             0x80, index, sub, code
#include "exo/hil/sdo.hpp"

#include <algorithm>
#include <cstdio>

#include "exo/hil/canopen.hpp"

namespace exo::hil {

using canopen::get_u16;
using canopen::get_u32;
using canopen::put_u16;
using canopen::put_u32;

// --- object dictionary

OdEntry& ObjectDictionary::add(OdEntry e) {
  entries_.push_back(std::move(e));
  return entries_.back();
}

OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t sub) {
  for (OdEntry& e : entries_)
    if (e.index == index && e.sub == sub) return &e;
  return nullptr;
}
const OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t sub) const {
  for (const OdEntry& e : entries_)
    if (e.index == index && e.sub == sub) return &e;
  return nullptr;
}

std::uint32_t ObjectDictionary::get(std::uint16_t index, std::uint8_t sub) const {
  const OdEntry* e = find(index, sub);
  return e ? e->value : 0;
}

void ObjectDictionary::set(std::uint16_t index, std::uint8_t sub, std::uint32_t value) {
  if (OdEntry* e = find(index, sub)) e->value = value;
}

namespace {
bool has_index(const std::vector<OdEntry>& entries, std::uint16_t index) {
  return std::any_of(entries.begin(), entries.end(),
                     [&](const OdEntry& e) { return e.index == index; });
}
}  // namespace

std::uint32_t ObjectDictionary::read(std::uint16_t index, std::uint8_t sub,
                                     std::vector<std::uint8_t>& out) const {
  const OdEntry* e = find(index, sub);
  if (!e) return has_index(entries_, index) ? canopen::kAbortNoSubindex : canopen::kAbortNoObject;
  if (!e->readable) return canopen::kAbortWriteOnly;
  out.clear();
  if (e->size == 0) {
    out.assign(e->text.begin(), e->text.end());
  } else {
    for (int i = 0; i < e->size; ++i) out.push_back(static_cast<std::uint8_t>(e->value >> (8 * i)));
  }
  return 0;
}

std::uint32_t ObjectDictionary::write(std::uint16_t index, std::uint8_t sub,
                                      std::span<const std::uint8_t> data) {
  OdEntry* e = find(index, sub);
  if (!e) return has_index(entries_, index) ? canopen::kAbortNoSubindex : canopen::kAbortNoObject;
  if (!e->writable) return canopen::kAbortReadOnly;
  if (e->size == 0) {
    if (data.size() > 64) return canopen::kAbortLength;
    e->text.assign(data.begin(), data.end());
  } else {
    if (data.size() != e->size) return canopen::kAbortLength;
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < data.size(); ++i)
      v |= static_cast<std::uint32_t>(data[i]) << (8 * i);
    if (e->check) {
      if (const std::uint32_t code = e->check(v)) return code;
    }
    e->value = v;
  }
  if (e->on_write) e->on_write(*e);
  return 0;
}

// --- server

can_frame SdoServer::abort(std::uint16_t index, std::uint8_t sub, std::uint32_t code) {
  mode_ = Mode::kIdle;
  can_frame r = make_frame(canopen::kSdoTx + node_, {0x80, 0, 0, sub, 0, 0, 0, 0});
  put_u16(r.data + 1, index);
  put_u32(r.data + 4, code);
  return r;
}

std::optional<can_frame> SdoServer::handle(const can_frame& q) {
  if (q.can_id != canopen::kSdoRx + node_) return std::nullopt;
  if (q.can_dlc != 8) return abort(index_, sub_, canopen::kAbortCommand);
  const std::uint8_t cs = q.data[0];
  const std::uint8_t ccs = cs >> 5;
  can_frame r = make_frame(canopen::kSdoTx + node_, {0, 0, 0, 0, 0, 0, 0, 0});
  if (ccs == 4) {  // abort from the client
    mode_ = Mode::kIdle;
    return std::nullopt;
  }
  if (ccs == 1 || ccs == 2) {  // initiate download / upload
    const std::uint16_t index = get_u16(q.data + 1);
    const std::uint8_t sub = q.data[3];
    index_ = index;
    sub_ = sub;
    if (intercept) {
      if (const std::uint32_t code = intercept(index, sub)) {
        if (code == 0xFFFFFFFF) return std::nullopt;  // silent: the client times out
        return abort(index, sub, code);
      }
    }
    put_u16(r.data + 1, index);
    r.data[3] = sub;
    if (ccs == 1) {
      const bool expedited = (cs & 0x02) != 0;
      if (expedited) {
        // size indicated: 4 - n; else the object's own size
        const OdEntry* target = od_.find(index, sub);
        const std::size_t unsized = target && target->size > 0 ? target->size : 4;
        const std::size_t n = (cs & 0x01) ? 4 - ((cs >> 2) & 0x03) : unsized;
        if (const std::uint32_t code = od_.write(index, sub, {q.data + 4, n}))
          return abort(index, sub, code);
        r.data[0] = 0x60;
        mode_ = Mode::kIdle;
        return r;
      }
      const OdEntry* e = od_.find(index, sub);
      if (!e) return abort(index, sub, canopen::kAbortNoObject);
      if (!e->writable) return abort(index, sub, canopen::kAbortReadOnly);
      expected_ = (cs & 0x01) ? get_u32(q.data + 4) : 0;
      if (expected_ > 64) return abort(index, sub, canopen::kAbortLength);
      buffer_.clear();
      toggle_ = false;
      mode_ = Mode::kDownload;
      r.data[0] = 0x60;
      return r;
    }
    // upload
    if (const std::uint32_t code = od_.read(index, sub, buffer_)) return abort(index, sub, code);
    if (!buffer_.empty() && buffer_.size() <= 4) {  // (an empty string goes segmented, size 0)
      r.data[0] = static_cast<std::uint8_t>(0x43 | ((4 - buffer_.size()) << 2));
      std::copy(buffer_.begin(), buffer_.end(), r.data + 4);
      mode_ = Mode::kIdle;
      return r;
    }
    r.data[0] = 0x41;
    put_u32(r.data + 4, static_cast<std::uint32_t>(buffer_.size()));
    offset_ = 0;
    toggle_ = false;
    mode_ = Mode::kUpload;
    return r;
  }
  if (ccs == 0 && mode_ == Mode::kDownload) {  // download segment
    const bool t = (cs & 0x10) != 0;
    if (t != toggle_) return abort(index_, sub_, canopen::kAbortToggle);
    const std::size_t n = 7 - ((cs >> 1) & 0x07);
    buffer_.insert(buffer_.end(), q.data + 1, q.data + 1 + n);
    if (buffer_.size() > 64) return abort(index_, sub_, canopen::kAbortLength);
    r.data[0] = static_cast<std::uint8_t>(0x20 | (toggle_ ? 0x10 : 0));
    toggle_ = !toggle_;
    if (cs & 0x01) {  // last segment
      mode_ = Mode::kIdle;
      if (expected_ != 0 && buffer_.size() != expected_)
        return abort(index_, sub_, canopen::kAbortLength);
      if (const std::uint32_t code = od_.write(index_, sub_, buffer_))
        return abort(index_, sub_, code);
    }
    return r;
  }
  if (ccs == 3 && mode_ == Mode::kUpload) {  // upload segment request
    const bool t = (cs & 0x10) != 0;
    if (t != toggle_) return abort(index_, sub_, canopen::kAbortToggle);
    const std::size_t n = std::min<std::size_t>(7, buffer_.size() - offset_);
    const bool last = offset_ + n == buffer_.size();
    r.data[0] = static_cast<std::uint8_t>((toggle_ ? 0x10 : 0) | ((7 - n) << 1) | (last ? 1 : 0));
    std::copy_n(buffer_.begin() + static_cast<std::ptrdiff_t>(offset_), n, r.data + 1);
    offset_ += n;
    toggle_ = !toggle_;
    if (last) mode_ = Mode::kIdle;
    return r;
  }
  return abort(index_, sub_, canopen::kAbortCommand);
}

// --- client

void SdoClient::begin(std::uint16_t index, std::uint8_t sub, Clock::time_point now,
                      std::chrono::microseconds timeout) noexcept {
  index_ = index;
  sub_ = sub;
  abort_ = 0;
  timed_out_ = false;
  toggle_ = false;
  offset_ = 0;
  timeout_ = timeout;
  deadline_ = now + timeout;
  state_ = State::kBusy;
}

bool SdoClient::download(CanBus& bus, std::uint16_t index, std::uint8_t sub,
                         std::span<const std::uint8_t> data, Clock::time_point now,
                         std::chrono::microseconds timeout) noexcept {
  if (state_ == State::kBusy || data.size() > kMaxData || data.empty()) return false;
  begin(index, sub, now, timeout);
  upload_ = false;
  std::copy(data.begin(), data.end(), data_.begin());
  size_ = data.size();
  can_frame f = make_frame(canopen::kSdoRx + node_, {0, 0, 0, sub, 0, 0, 0, 0});
  put_u16(f.data + 1, index);
  segmented_ = size_ > 4;
  if (!segmented_) {
    f.data[0] = static_cast<std::uint8_t>(0x23 | ((4 - size_) << 2));
    std::copy_n(data_.begin(), size_, f.data + 4);
  } else {
    f.data[0] = 0x21;
    put_u32(f.data + 4, static_cast<std::uint32_t>(size_));
  }
  (void)bus.send(f);
  return true;
}

bool SdoClient::download_value(CanBus& bus, std::uint16_t index, std::uint8_t sub,
                               std::uint32_t value, int bytes, Clock::time_point now,
                               std::chrono::microseconds timeout) noexcept {
  std::array<std::uint8_t, 4> b{};
  put_u32(b.data(), value);
  return download(bus, index, sub, {b.data(), static_cast<std::size_t>(std::clamp(bytes, 1, 4))},
                  now, timeout);
}

bool SdoClient::upload(CanBus& bus, std::uint16_t index, std::uint8_t sub, Clock::time_point now,
                       std::chrono::microseconds timeout) noexcept {
  if (state_ == State::kBusy) return false;
  begin(index, sub, now, timeout);
  upload_ = true;
  segmented_ = false;
  size_ = 0;
  can_frame f = make_frame(canopen::kSdoRx + node_, {0x40, 0, 0, sub, 0, 0, 0, 0});
  put_u16(f.data + 1, index);
  (void)bus.send(f);
  return true;
}

void SdoClient::fail(CanBus& bus, std::uint32_t code, bool tell_server) noexcept {
  abort_ = code;
  state_ = State::kFailed;
  if (tell_server) {
    can_frame f = make_frame(canopen::kSdoRx + node_, {0x80, 0, 0, sub_, 0, 0, 0, 0});
    put_u16(f.data + 1, index_);
    put_u32(f.data + 4, code);
    (void)bus.send(f);
  }
}

void SdoClient::send_segment(CanBus& bus) noexcept {
  const std::size_t n = std::min<std::size_t>(7, size_ - offset_);
  const bool last = offset_ + n == size_;
  can_frame f = make_frame(canopen::kSdoRx + node_, {0, 0, 0, 0, 0, 0, 0, 0});
  f.data[0] = static_cast<std::uint8_t>((toggle_ ? 0x10 : 0) | ((7 - n) << 1) | (last ? 1 : 0));
  std::copy_n(data_.begin() + static_cast<std::ptrdiff_t>(offset_), n, f.data + 1);
  offset_ += n;
  (void)bus.send(f);
}

bool SdoClient::on_frame(CanBus& bus, const can_frame& f, Clock::time_point now) noexcept {
  if (f.can_id != canopen::kSdoTx + node_) return false;
  if (state_ != State::kBusy) return true;  // late answer of a finished transfer
  if (f.can_dlc != 8) {
    fail(bus, canopen::kAbortCommand, true);
    return true;
  }
  const std::uint8_t cs = f.data[0];
  const std::uint8_t scs = cs >> 5;
  deadline_ = now + timeout_;
  if (scs == 4) {  // the server aborted (this transfer: a late abort of an earlier one is not)
    if (get_u16(f.data + 1) != index_ || f.data[3] != sub_) return true;
    abort_ = get_u32(f.data + 4);
    state_ = State::kFailed;
    return true;
  }
  // an initiate answer (scs 2 upload, 3 download) names its object: one for another object is
  // a late answer of an earlier transfer (timed out, or cut short by a reboot), not this one's
  if ((scs == 2 || scs == 3) && (get_u16(f.data + 1) != index_ || f.data[3] != sub_)) return true;
  // likewise a segment answer while this transfer waits for its initiate answer
  const bool awaiting_initiate = upload_ ? !segmented_ : offset_ == 0;
  if (awaiting_initiate && (scs == 0 || scs == 1)) return true;
  if (!upload_) {
    if (!segmented_) {
      if (scs == 3) {
        state_ = State::kDone;
      } else {
        fail(bus, canopen::kAbortCommand, true);
      }
      return true;
    }
    if (offset_ == 0 && scs == 3) {  // initiate acknowledged: the first segment
      send_segment(bus);
      return true;
    }
    if (scs == 1 && ((cs & 0x10) != 0) == toggle_) {  // segment acknowledged
      toggle_ = !toggle_;
      if (offset_ == size_) {
        state_ = State::kDone;
      } else {
        send_segment(bus);
      }
      return true;
    }
    fail(bus, scs == 1 ? canopen::kAbortToggle : canopen::kAbortCommand, true);
    return true;
  }
  // upload
  if (!segmented_ && scs == 2) {
    if (cs & 0x02) {  // expedited
      const std::size_t n = (cs & 0x01) ? 4 - ((cs >> 2) & 0x03) : 4;
      std::copy_n(f.data + 4, n, data_.begin());
      size_ = n;
      state_ = State::kDone;
      return true;
    }
    const std::uint32_t total = (cs & 0x01) ? get_u32(f.data + 4) : 0;
    if (total > kMaxData) {
      fail(bus, canopen::kAbortLength, true);
      return true;
    }
    segmented_ = true;
    size_ = 0;
    expected_ = (cs & 0x01) ? total : kMaxData + 1;  // kMaxData + 1: not indicated
    can_frame q = make_frame(canopen::kSdoRx + node_, {0x60, 0, 0, 0, 0, 0, 0, 0});
    (void)bus.send(q);
    return true;
  }
  if (segmented_ && scs == 0) {
    if (((cs & 0x10) != 0) != toggle_) {
      fail(bus, canopen::kAbortToggle, true);
      return true;
    }
    const std::size_t n = 7 - ((cs >> 1) & 0x07);
    if (size_ + n > kMaxData) {
      fail(bus, canopen::kAbortLength, true);
      return true;
    }
    std::copy_n(f.data + 1, n, data_.begin() + static_cast<std::ptrdiff_t>(size_));
    size_ += n;
    toggle_ = !toggle_;
    if (cs & 0x01) {
      if (expected_ <= kMaxData && size_ != expected_) {
        fail(bus, canopen::kAbortLength, true);  // fewer or more bytes than announced
      } else {
        state_ = State::kDone;
      }
    } else {
      can_frame q =
          make_frame(canopen::kSdoRx + node_,
                     {static_cast<std::uint8_t>(0x60 | (toggle_ ? 0x10 : 0)), 0, 0, 0, 0, 0, 0, 0});
      (void)bus.send(q);
    }
    return true;
  }
  fail(bus, canopen::kAbortCommand, true);
  return true;
}

void SdoClient::poll(CanBus& bus, Clock::time_point now) noexcept {
  if (state_ == State::kBusy && now >= deadline_) {
    timed_out_ = true;
    fail(bus, canopen::kAbortTimeout, true);
  }
}

std::uint32_t SdoClient::value() const noexcept {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < std::min<std::size_t>(size_, 4); ++i)
    v |= static_cast<std::uint32_t>(data_[i]) << (8 * i);
  return v;
}

const char* SdoClient::describe(char* buf, std::size_t size) const noexcept {
  std::snprintf(buf, size, "%s 0x%04X:%02X", upload_ ? "upload" : "download", index_, sub_);
  return buf;
}

}  // namespace exo::hil
