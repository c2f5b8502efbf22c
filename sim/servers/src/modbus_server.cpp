#include "gyrocal/sim/modbus_server.hpp"

#include <arpa/inet.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "gyrocal/api/protocol/modbus_crc.hpp"

namespace gyrocal::sim {

namespace {

constexpr int kReadHolding = 0x03;
constexpr int kWriteSingle = 0x06;
constexpr int kWriteMultiple = 0x10;
// Read/write multiple (docs/protocols.md "One round trip"): after the function code, read
// address, read count, write address, write count, byte count, then the words to write.
constexpr int kWriteRead = 0x17;

std::uint16_t be16(const std::uint8_t* p) {
    return static_cast<std::uint16_t>((p[0] << 8U) | p[1]);
}

std::runtime_error modbus_failure(const std::string& what) {
    return std::runtime_error(what + ": " + modbus_strerror(errno));
}

// An integer register holds its raw value modulo 2^bits, as a counter does (docs/protocols.md
// "Protocols": position_mdeg past ±2147483.647° goes on from the other end).
double wrapped(const protocol::RegisterField& f, double value) {
    int bits = 0;
    bool is_signed = false;
    switch (f.type) {
        case protocol::RegisterType::int16:
            bits = 16;
            is_signed = true;
            break;
        case protocol::RegisterType::uint16:
            bits = 16;
            break;
        case protocol::RegisterType::int32:
            bits = 32;
            is_signed = true;
            break;
        case protocol::RegisterType::uint32:
            bits = 32;
            break;
        case protocol::RegisterType::float32:
        case protocol::RegisterType::float64:
            return value;
    }
    const double raw = std::round(value / f.scale);
    if (!std::isfinite(raw)) {
        return value;  // encode_field refuses it
    }
    const double modulus = std::ldexp(1.0, bits);
    double r = std::fmod(raw, modulus);
    if (r < 0.0) {
        r += modulus;
    }
    if (is_signed && r >= modulus / 2.0) {
        r -= modulus;
    }
    return r * f.scale;
}

// A refusal's command_result (docs/protocols.md "Protocols"): 1 invalid state, 2 fault, 3 not
// supported, 5 bad parameter (4, unknown command, is decided before the station is asked).
std::int16_t command_result(const Result<void>& r) {
    if (r.ok()) {
        return 0;
    }
    switch (r.error().code) {
        case Errc::invalid_state:
            return 1;
        case Errc::fault:
            return 2;
        case Errc::invalid_argument:
            return 5;
        default:
            return 3;
    }
}

// libmodbus sleeps a server's response timeout before it answers a request it flushes (more
// than 125 registers: ILLEGAL DATA VALUE). A controller answers at once: 1 ms.
void answer_at_once(modbus_t* ctx) {
    modbus_set_response_timeout(ctx, 0, 1000);
}

}  // namespace

// ---------------------------------------------------------------- turntable registers

TurntableRegisters::TurntableRegisters(SimStation& station, protocol::RegisterMap map)
    : station_(station), map_(std::move(map)), fifo_(protocol::latch_fifo_layout(map_)) {}

int TurntableRegisters::register_count() const {
    const int end = map_.end_address();
    return fifo_ ? std::max(end, fifo_->end_address(kLatchFifoDepth)) : end;
}

void TurntableRegisters::put(std::span<std::uint16_t> regs, const char* name, double value) const {
    const protocol::RegisterField* f = map_.find(name);
    if (f == nullptr) {
        return;  // a vendor map may leave a field out
    }
    const auto address = static_cast<std::size_t>(f->address);
    const auto words = protocol::word_count(f->type);
    if (address + words <= regs.size()) {
        (void)protocol::encode_field(*f, wrapped(*f, value), regs.subspan(address, words));
    }
}

double TurntableRegisters::get(std::span<const std::uint16_t> regs, const char* name) const {
    const protocol::RegisterField* f = map_.find(name);
    if (f == nullptr) {
        return 0.0;
    }
    const auto address = static_cast<std::size_t>(f->address);
    const auto words = protocol::word_count(f->type);
    if (address + words > regs.size()) {
        return 0.0;
    }
    return protocol::decode_field(*f, regs.subspan(address, words));
}

void TurntableRegisters::refresh(std::span<std::uint16_t> regs) {
    const std::lock_guard<std::mutex> lock(mutex_);
    const TableSnapshot s = station_.table();
    put(regs, "status", s.status.bits());
    put(regs, "fault_code", s.status.fault_code);
    put(regs, "position_deg", s.position_deg);
    put(regs, "rate_deg_s", s.rate_deg_s);
    put(regs, "target_deg", s.target_deg);
    put(regs, "pointing", static_cast<double>(s.pointing));
    put(regs, "command_result", last_result_);
    put(regs, "command_ack", last_seq_);
    if (const auto latch = station_.table_latch()) {
        put(regs, "latch_trigger_id", latch->trigger_id);
        put(regs, "latch_position_deg", latch->position_deg);
        put(regs, "latch_time_s", latch->t);
    }
    put(regs, "time_s", s.t);
    if (fifo_ && static_cast<int>(regs.size()) >= fifo_->end_address(kLatchFifoDepth)) {
        // The latch FIFO: the last latches, newest first; unfilled entries read 0.
        put(regs, "latch_fifo_depth", kLatchFifoDepth);
        put(regs, "latch_fifo_time_s", s.t);
        const auto words = regs.subspan(static_cast<std::size_t>(fifo_->first_address()));
        const auto latches = station_.table_latches(kLatchFifoDepth);
        for (int k = 0; k < kLatchFifoDepth; ++k) {
            protocol::LatchFifoEntry e;
            if (static_cast<std::size_t>(k) < latches.size()) {
                const TableLatch& l = latches[static_cast<std::size_t>(k)];
                e = {l.trigger_id, l.position_deg, l.t, l.status_bits};
            }
            (void)fifo_->put_entry(words, k, e);
        }
    }
    put(regs, "max_rate_deg_s", station_.params().turntable.max_rate_deg_s);
    put(regs, "accel_deg_s2", station_.params().turntable.accel_deg_s2);
    put(regs, "position_mdeg", s.position_deg);
}

void TurntableRegisters::written(std::span<std::uint16_t> regs, int /*address*/, int /*count*/) {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto seq = static_cast<std::uint16_t>(get(regs, "cmd_seq"));
    if (seq == last_seq_) {
        // No new cmd_seq (a retry, or a write of parameters only): nothing runs. A write that
        // makes cmd_seq differ from command_ack runs the block as the registers now hold it,
        // so a lone write of cmd_seq runs the last command's code and parameters again.
        return;
    }
    const auto code = static_cast<int>(get(regs, "cmd_code"));
    const double target = get(regs, "cmd_target_deg");
    const double rate = get(regs, "cmd_rate_deg_s");
    const auto pointing_code = static_cast<int>(get(regs, "cmd_pointing"));
    Result<void> r;
    switch (code) {
        case 1:
            r = station_.move_to(target, rate);
            break;
        case 2:
            r = station_.move_by(target, rate);
            break;
        case 3:
            r = station_.spin(rate);
            break;
        case 4:
            r = station_.stop();
            break;
        case 5:
            station_.emergency_stop();
            break;
        case 6:
            r = station_.clear_fault();
            break;
        case 7:
            r = station_.zero_table();
            break;
        case 8:
            if (pointing_code < 0 || pointing_code > 4) {
                r = make_error(Errc::invalid_argument, "unknown pointing code");
            } else {
                r = station_.set_pointing(static_cast<Pointing>(pointing_code));
            }
            break;
        case 9:
            station_.latch_table(static_cast<std::uint32_t>(get(regs, "cmd_trigger_id")));
            break;
        default:
            r = make_error(Errc::not_supported, "unknown command");
            last_result_ = 4;
            last_seq_ = seq;
            return;
    }
    last_result_ = command_result(r);
    last_seq_ = seq;
}

// ---------------------------------------------------------------- environment registers

EnvironmentRegisters::EnvironmentRegisters(SimStation& station, protocol::RegisterMap map)
    : station_(station), map_(std::move(map)) {}

void EnvironmentRegisters::refresh(std::span<std::uint16_t> regs) {
    const EnvironmentReading e = station_.environment();
    const auto put = [&](const char* name, double v) {
        if (const auto* f = map_.find(name)) {
            const auto a = static_cast<std::size_t>(f->address);
            const auto w = protocol::word_count(f->type);
            if (a + w <= regs.size()) {
                (void)protocol::encode_field(*f, v, regs.subspan(a, w));
            }
        }
    };
    put("temperature_c", e.temperature_c);
    put("humidity_pct", e.humidity_pct);
    put("status", 0.0);
}

// ---------------------------------------------------------------- the server

ModbusServer::ModbusServer(ModbusDevice& device, LinkFaults& faults)
    : device_(device), faults_(faults) {
    const int registers = device_.register_count();
    mapping_ =
        modbus_mapping_new_start_address(0, 0, 0, 0, 0, static_cast<unsigned>(registers), 0, 0);
    if (mapping_ == nullptr) {
        throw modbus_failure("modbus_mapping_new");
    }
}

std::unique_ptr<ModbusServer> ModbusServer::tcp(ModbusDevice& device, LinkFaults& faults,
                                                const std::string& bind, int port) {
    std::unique_ptr<ModbusServer> s(new ModbusServer(device, faults));
    s->bind_ = bind == "localhost" ? std::string{"127.0.0.1"} : bind;
    s->ctx_ = modbus_new_tcp(s->bind_.c_str(), port);
    if (s->ctx_ == nullptr) {
        throw modbus_failure("modbus_new_tcp");
    }
    answer_at_once(s->ctx_);
    s->listen_fd_ = modbus_tcp_listen(s->ctx_, 4);
    if (s->listen_fd_ < 0) {
        throw modbus_failure("modbus_tcp_listen on " + s->bind_ + ":" + std::to_string(port));
    }
    sockaddr_in addr{};
    socklen_t len = sizeof addr;
    if (::getsockname(s->listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
        s->port_ = ntohs(addr.sin_port);
    }
    return s;
}

std::unique_ptr<ModbusServer> ModbusServer::rtu(ModbusDevice& device, LinkFaults& faults,
                                                int unit_id) {
    std::unique_ptr<ModbusServer> s(new ModbusServer(device, faults));
    s->rtu_ = true;
    s->unit_id_ = unit_id;
    s->pty_ = std::make_unique<Pty>();
    // The context never opens a device: it reads and writes the pty master it is given.
    s->ctx_ = modbus_new_rtu(s->pty_->slave_path().c_str(), 115200, 'N', 8, 1);
    if (s->ctx_ == nullptr) {
        throw modbus_failure("modbus_new_rtu");
    }
    modbus_set_slave(s->ctx_, unit_id);
    answer_at_once(s->ctx_);
    modbus_set_socket(s->ctx_, s->pty_->master());
    return s;
}

ModbusServer::~ModbusServer() {
    stop();
    for (int fd : clients_) {
        ::close(fd);
    }
    if (listen_fd_ >= 0) {
        ::close(listen_fd_);
    }
    if (ctx_ != nullptr) {
        modbus_free(ctx_);  // does not close: the descriptors were ours
    }
    if (mapping_ != nullptr) {
        modbus_mapping_free(mapping_);
    }
}

std::string ModbusServer::endpoint() const {
    return rtu_ ? pty_->slave_path() : bind_ + ":" + std::to_string(port_);
}

void ModbusServer::close_client(int fd) {
    ::close(fd);
    std::erase(clients_, fd);
}

bool ModbusServer::serve_once() {
    std::vector<pollfd> fds;
    fds.push_back({stop_fd(), POLLIN, 0});
    if (rtu_) {
        if (pty_ && pty_->open()) {
            fds.push_back({pty_->master(), POLLIN, 0});
        }
    } else {
        fds.push_back({listen_fd_, POLLIN, 0});
        for (int fd : clients_) {
            fds.push_back({fd, POLLIN, 0});
        }
    }
    if (::poll(fds.data(), fds.size(), -1) < 0) {
        return errno == EINTR;
    }
    if (fds[0].revents != 0) {
        return false;
    }
    for (std::size_t i = 1; i < fds.size(); ++i) {
        if (fds[i].revents == 0) {
            continue;
        }
        if (!rtu_ && fds[i].fd == listen_fd_) {
            const int client = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
            if (client >= 0) {
                clients_.push_back(client);
            }
            continue;
        }
        if (rtu_ && (fds[i].revents & (POLLHUP | POLLERR)) != 0 && (fds[i].revents & POLLIN) == 0) {
            // No driver has the pty open right now; wait a little instead of spinning.
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
            continue;
        }
        serve(fds[i].fd);
    }
    return true;
}

bool ModbusServer::writes_read_only(const std::uint8_t* query) const {
    const int h = modbus_get_header_length(ctx_);
    const int function = query[h];
    int address = 0;
    int count = 0;
    if (function == kWriteSingle) {
        address = be16(query + h + 1);
        count = 1;
    } else if (function == kWriteMultiple) {
        address = be16(query + h + 1);
        count = be16(query + h + 3);
    } else if (function == kWriteRead) {
        address = be16(query + h + 5);
        count = be16(query + h + 7);
    } else {
        return false;
    }
    for (int r = address; r < address + count; ++r) {
        bool writable = false;
        for (const auto& f : device_.map().fields) {
            const int words = static_cast<int>(protocol::word_count(f.type));
            if (r >= f.address && r < f.address + words) {
                writable = f.writable;
                break;
            }
        }
        if (!writable) {
            return true;
        }
    }
    return false;
}

void ModbusServer::apply_write(const std::uint8_t* query) {
    const int h = modbus_get_header_length(ctx_);
    const int function = query[h];
    const int address = be16(query + h + 1);
    if (function == kWriteSingle) {
        if (address < mapping_->nb_registers) {
            mapping_->tab_registers[address] = be16(query + h + 3);
        }
        return;
    }
    if (function == kWriteRead) {
        const int at = be16(query + h + 5);
        const int n = be16(query + h + 7);
        for (int i = 0; i < n && at + i < mapping_->nb_registers; ++i) {
            mapping_->tab_registers[at + i] = be16(query + h + 10 + 2 * i);
        }
        return;
    }
    const int count = be16(query + h + 3);
    for (int i = 0; i < count && address + i < mapping_->nb_registers; ++i) {
        mapping_->tab_registers[address + i] = be16(query + h + 6 + 2 * i);
    }
}

int ModbusServer::write_address(const std::uint8_t* query) const {
    const int h = modbus_get_header_length(ctx_);
    return be16(query + h + (query[h] == kWriteRead ? 5 : 1));
}

// Answers with a reply whose integrity check fails: a wrong CRC on RTU, a wrong transaction
// id on TCP, for the three functions served.
bool ModbusServer::reply_faulted(int fd, const std::uint8_t* query, int /*length*/) {
    const int h = modbus_get_header_length(ctx_);
    const int function = query[h];
    std::vector<std::uint8_t> pdu{static_cast<std::uint8_t>(function)};
    if (function == kReadHolding || function == kWriteRead) {
        const int address = be16(query + h + 1);
        const int count = std::min<int>(be16(query + h + 3), 125);
        pdu.push_back(static_cast<std::uint8_t>(2 * count));
        for (int i = 0; i < count; ++i) {
            const int r = address + i;
            const std::uint16_t v =
                r < mapping_->nb_registers ? mapping_->tab_registers[r] : std::uint16_t{0};
            pdu.push_back(static_cast<std::uint8_t>(v >> 8U));
            pdu.push_back(static_cast<std::uint8_t>(v & 0xFFU));
        }
    } else {
        pdu.insert(pdu.end(), query + h + 1, query + h + 5);  // echo address and count/value
    }
    std::vector<std::uint8_t> adu;
    if (rtu_) {
        adu.push_back(query[0]);
        adu.insert(adu.end(), pdu.begin(), pdu.end());
        const std::uint16_t crc = protocol::crc16_modbus(adu) ^ 0xFFFFU;  // wrong on purpose
        adu.push_back(static_cast<std::uint8_t>(crc & 0xFFU));
        adu.push_back(static_cast<std::uint8_t>(crc >> 8U));
    } else {
        const std::uint16_t tid = static_cast<std::uint16_t>(be16(query) + 1U);  // wrong
        const auto len = static_cast<std::uint16_t>(pdu.size() + 1);
        adu = {static_cast<std::uint8_t>(tid >> 8U),
               static_cast<std::uint8_t>(tid & 0xFFU),
               0,
               0,
               static_cast<std::uint8_t>(len >> 8U),
               static_cast<std::uint8_t>(len & 0xFFU),
               query[6]};
        adu.insert(adu.end(), pdu.begin(), pdu.end());
    }
    return ::write(fd, adu.data(), adu.size()) == static_cast<ssize_t>(adu.size());
}

void ModbusServer::serve(int fd) {
    std::array<std::uint8_t, MODBUS_TCP_MAX_ADU_LENGTH> query{};
    modbus_set_socket(ctx_, fd);
    const int length = modbus_receive(ctx_, query.data());
    if (length < 0) {
        if (!rtu_) {
            close_client(fd);  // the client went away or sent garbage: drop it
        } else {
            modbus_flush(ctx_);
        }
        return;
    }
    if (length == 0) {
        return;  // RTU: addressed to another unit
    }
    ++requests_;
    if (faults_.silent.load() || LinkFaults::take(faults_.drop_replies)) {
        return;
    }
    if (const int delay = faults_.delay_ms.load(); delay > 0 && !pause_ms(delay)) {
        return;  // stopping
    }
    if (LinkFaults::take(faults_.close_next)) {
        if (rtu_) {
            pty_->hang_up();
        } else {
            close_client(fd);
        }
        return;
    }
    const int h = modbus_get_header_length(ctx_);
    const int function = query[static_cast<std::size_t>(h)];
    const std::span<std::uint16_t> regs(mapping_->tab_registers,
                                        static_cast<std::size_t>(mapping_->nb_registers));
    // RTU unit 0 is a broadcast: a write is executed and nothing is answered, a read is
    // ignored (Modbus over serial line, 2.1). libmodbus has filtered out other units.
    const bool broadcast = rtu_ && query[0] == MODBUS_BROADCAST_ADDRESS;
    const bool write_read = function == kWriteRead && !faults_.no_write_read.load();
    const bool write = function == kWriteSingle || function == kWriteMultiple || write_read;
    if (function != kReadHolding && !write) {
        // Coils, inputs, input registers, mask: none is served (nor 23 with no_write_read).
        if (!broadcast) {
            modbus_reply_exception(ctx_, query.data(), MODBUS_EXCEPTION_ILLEGAL_FUNCTION);
        }
        return;
    }
    if (broadcast && !write) {
        return;
    }
    if (!write) {
        device_.refresh(regs);
    }
    if (LinkFaults::take(faults_.exception_replies)) {
        if (!broadcast) {
            modbus_reply_exception(ctx_, query.data(), MODBUS_EXCEPTION_SLAVE_OR_SERVER_BUSY);
        }
        return;
    }
    if (writes_read_only(query.data())) {
        if (!broadcast) {
            modbus_reply_exception(ctx_, query.data(), MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS);
        }
        return;
    }
    if (broadcast) {
        apply_write(query.data());
        device_.written(regs, write_address(query.data()), 0);
        return;
    }
    if (LinkFaults::take(faults_.corrupt_replies)) {
        // The request itself is good and takes effect; only the answer is damaged, so the
        // client sees a CRC (RTU) or transaction (TCP) error and retries.
        if (write) {
            apply_write(query.data());
            device_.written(regs, write_address(query.data()), 0);
        }
        if (write_read) {
            device_.refresh(regs);
        }
        reply_faulted(fd, query.data(), length);
        return;
    }
    if (write) {
        // Act before acknowledging, as a controller does: once the client has the reply, the
        // command has taken effect (it may advance virtual time the very next moment).
        apply_write(query.data());
        device_.written(regs, write_address(query.data()), 0);
    }
    if (write_read) {
        // 23 reads after its write: the reply shows the command's outcome (its latch).
        device_.refresh(regs);
    }
    modbus_reply(ctx_, query.data(), length, mapping_);
}

}  // namespace gyrocal::sim
