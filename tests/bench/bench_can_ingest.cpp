// CAN sample ingest over the socketpair carrier (issue 4: target ≥ 200,000 frames/s, no loss).
// A producer thread plays the DAQ: it answers the driver's status request, then writes N
// sample frame pairs (sequence numbers counting on, counter rising by one per sample) as fast
// as the socket takes them, with blocking writes. The driver's receive path (take_samples on
// a RealClock) ingests them. Prints frames/s and the lost count; not a ctest test.
//
//   bench_can_ingest [sample_pairs]   (default 500000 pairs = 1,000,000 frames)

#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "gyrocal/api/protocol/gyro_status.hpp"
#include "gyrocal/drivers/can/socketcan_gyro.hpp"

using namespace gyrocal;

namespace {

bool write_frame(int fd, const protocol::CanFrame& f) {
    const auto wire = protocol::to_wire(f);
    return ::send(fd, wire.data(), wire.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(wire.size());
}

}  // namespace

int main(int argc, char** argv) {
    const std::size_t pairs = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 500'000;
    int fds[2];
    if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds) != 0) {
        std::perror("socketpair");
        return 1;
    }
    const protocol::GyroCanLayout layout;
    std::thread producer([&] {
        // The driver's connect: one status command, answered.
        std::array<std::uint8_t, 16> in{};
        if (::recv(fds[0], in.data(), in.size(), 0) != 16) {
            return;
        }
        (void)write_frame(fds[0], protocol::encode_reply(layout, protocol::GyroCommand::status, 0));
        for (std::size_t i = 0; i < pairs; ++i) {
            protocol::GyroSampleWire s;
            s.counter = static_cast<std::uint32_t>(i);
            s.sequence = static_cast<std::uint8_t>(i & 0xFFU);
            s.status = protocol::kStatusStreaming;
            s.angle_ndeg = static_cast<std::int64_t>(i) * 361'272;  // ≈ 1e9/2768 n° per count
            const auto frames = protocol::encode_sample(layout, s).value();
            if (!write_frame(fds[0], frames.first) || !write_frame(fds[0], frames.second)) {
                return;
            }
        }
    });

    RealClock clock;
    drivers::SocketCanGyro gyro("gyro", clock, drivers::CanGyroOptions{},
                                drivers::socketpair_carrier_factory(fds[1]));
    if (!gyro.connect() || !gyro.activate()) {
        std::fprintf(stderr, "the driver did not connect\n");
        producer.join();
        return 1;
    }
    const auto start = std::chrono::steady_clock::now();
    std::size_t received = 0;
    std::int64_t last_counts = -1;
    bool continuous = true;
    while (received < pairs) {
        auto batch = gyro.take_samples();
        if (!batch) {
            std::fprintf(stderr, "ingest failed: %s\n", batch.error().describe().c_str());
            break;
        }
        for (const auto& s : batch.value()) {
            continuous = continuous && s.counts == last_counts + 1;
            last_counts = s.counts;
        }
        received += batch.value().size();
        if (std::chrono::steady_clock::now() - start > std::chrono::seconds(60)) {
            std::fprintf(stderr, "gave up after 60 s\n");
            break;
        }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    producer.join();
    const auto stats = gyro.stats();
    const double frames_per_s = static_cast<double>(2 * received) / seconds;
    std::printf(
        "bench_can_ingest: %zu sample pairs (%zu frames) in %.3f s: %.0f frames/s, "
        "%.0f samples/s; lost %llu, errors %llu, counts %s (target >= 200000 frames/s, "
        "0 lost)\n",
        received, 2 * received, seconds, frames_per_s, frames_per_s / 2.0,
        static_cast<unsigned long long>(stats.frames_lost),
        static_cast<unsigned long long>(stats.errors),
        continuous ? "continuous" : "NOT continuous");
    gyro.disconnect();
    ::close(fds[0]);
    ::close(fds[1]);
    return received == pairs ? 0 : 1;
}
