#pragma once
// The few socket calls the tap and the replayer share: loopback TCP and AF_UNIX
// SOCK_SEQPACKET (the CAN carrier), each throwing std::system_error naming what failed.

#include <cstddef>
#include <cstdint>
#include <string>

namespace gyrocal::sim::detail {

// A listening TCP socket on bind:port (0: ephemeral); *bound_port gets the port.
int listen_tcp(const std::string& bind, int port, int* bound_port);
int connect_tcp(const std::string& host, int port);
// A listening AF_UNIX SOCK_SEQPACKET socket at path (an old socket there is replaced).
int listen_unix(const std::string& path);
int connect_unix(const std::string& path);
// Writes every byte (a seqpacket socket: one datagram); false when the peer is gone.
bool send_all(int fd, const std::uint8_t* bytes, std::size_t size);
// One non-blocking read of at most `size` bytes: > 0 bytes read, 0 end of file (or a reset),
// -1 nothing to read now.
long read_some(int fd, std::uint8_t* bytes, std::size_t size);
// An eventfd for stopping a thread's poll.
int make_stop_fd();
void signal_stop(int fd);

}  // namespace gyrocal::sim::detail
