"""The simulated board: the board's logic Verilated and clocked from C++, its UART pins bridged
to a TCP socket on 127.0.0.1, so the host program drives it through ``socket://``.

The bridge program listens on a port (0: any free one; it prints ``listening PORT`` on its first
line), accepts one connection, and then clocks the design: bytes from the socket are sent on
``rx`` as 8N1 frames at the board's divisor, frames on ``tx`` are received the same way and
their bytes sent to the socket. Every loop is bounded: it exits when the host disconnects, after
``max_cycles`` clocks, after ``max_seconds`` of wall time, or when nobody connects within
``accept_seconds``; its last line on standard error gives the clocks simulated.
"""

import subprocess

from evohw.hdl.designs import DESIGNS
from evohw.sim.toolchain.verilated import verilate

__all__ = ["build_bridge", "start_bridge", "BRIDGE_SOURCE"]

BRIDGE_SOURCE = r"""
#include <arpa/inet.h>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include "Vtop.h"
#include "verilated.h"

static const int DIVISOR = %(divisor)d;

static double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int main(int argc, char** argv) {
    int port = 0;
    unsigned long long max_cycles = 1ULL << 40;
    double max_seconds = 3600, accept_seconds = 60;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--port")) port = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--max-cycles")) max_cycles = strtoull(argv[i + 1], 0, 10);
        else if (!strcmp(argv[i], "--max-seconds")) max_seconds = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--accept-seconds")) accept_seconds = atof(argv[i + 1]);
        else { fprintf(stderr, "unknown option %%s\n", argv[i]); return 2; }
    }
    int server = socket(AF_INET, SOCK_STREAM, 0);
    int one = 1;
    setsockopt(server, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);      // 127.0.0.1 only
    addr.sin_port = htons(port);
    if (bind(server, (sockaddr*)&addr, sizeof addr) || listen(server, 1)) {
        perror("bridge: bind/listen"); return 2;
    }
    socklen_t len = sizeof addr;
    getsockname(server, (sockaddr*)&addr, &len);
    printf("listening %%d\n", ntohs(addr.sin_port));
    fflush(stdout);
    pollfd wait_for{server, POLLIN, 0};
    if (poll(&wait_for, 1, (int)(accept_seconds * 1000)) <= 0) {
        fprintf(stderr, "bridge: nobody connected within %%g s\n", accept_seconds); return 3;
    }
    int link = accept(server, 0, 0);
    close(server);
    setsockopt(link, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);

    VerilatedContext ctx;
    Vtop top{&ctx};
    top.clk = 0; top.rx = 1; top.eval();               // the design resets itself at power-on

    std::deque<uint8_t> to_board, to_host;
    int rx_bits = 0, rx_timer = 0; unsigned rx_frame = 0;    // the frame on rx, LSB first
    int tx_state = 0, tx_timer = 0, tx_bit = 0; unsigned tx_shift = 0;   // receiving tx
    auto t0 = std::chrono::steady_clock::now();
    unsigned long long cycle = 0;
    const char* why = "the cycle limit";
    uint8_t buffer[4096];
    for (; cycle < max_cycles; cycle++) {
        if ((cycle & 1023) == 0) {                     // the socket, every 1,024 clocks
            ssize_t n;
            while ((n = recv(link, buffer, sizeof buffer, MSG_DONTWAIT)) > 0)
                to_board.insert(to_board.end(), buffer, buffer + n);
            if (n == 0) { why = "the host disconnected"; break; }
            while (!to_host.empty()) {
                size_t k = 0;
                while (k < to_host.size() && k < sizeof buffer) { buffer[k] = to_host[k]; k++; }
                ssize_t sent = send(link, buffer, k, MSG_DONTWAIT | MSG_NOSIGNAL);
                if (sent <= 0) break;
                to_host.erase(to_host.begin(), to_host.begin() + sent);
            }
            if ((cycle & ((1 << 20) - 1)) == 0 && seconds_since(t0) > max_seconds) {
                why = "the time limit"; break;
            }
        }
        // rx: a byte waiting is sent as start bit, 8 data bits, stop bit.
        if (rx_bits == 0 && !to_board.empty()) {
            rx_frame = (1u << 9) | ((unsigned)to_board.front() << 1);
            to_board.pop_front();
            rx_bits = 10; rx_timer = DIVISOR;
        }
        if (rx_bits) {
            top.rx = rx_frame & 1;
            if (--rx_timer == 0) { rx_frame >>= 1; rx_bits--; rx_timer = DIVISOR; }
        } else {
            top.rx = 1;
        }
        top.clk = 1; top.eval();
        top.clk = 0; top.eval();
        // tx: sampled mid-bit, as the board's receiver does.
        int line = top.tx;
        if (tx_state == 0) {
            if (!line) { tx_state = 1; tx_timer = DIVISOR / 2; }
        } else if (--tx_timer == 0) {
            tx_timer = DIVISOR;
            if (tx_state == 1) {
                if (line) tx_state = 0; else { tx_state = 2; tx_bit = 0; tx_shift = 0; }
            } else if (tx_state == 2) {
                tx_shift |= (unsigned)line << tx_bit;
                if (++tx_bit == 8) tx_state = 3;
            } else {
                if (line) to_host.push_back((uint8_t)tx_shift);
                else fprintf(stderr, "bridge: framing error on tx at clock %%llu\n", cycle);
                tx_state = 0;
            }
        }
    }
    while (!to_host.empty()) {                         // what the board said last
        size_t k = 0;
        while (k < to_host.size() && k < sizeof buffer) { buffer[k] = to_host[k]; k++; }
        ssize_t sent = send(link, buffer, k, MSG_NOSIGNAL);
        if (sent <= 0) break;
        to_host.erase(to_host.begin(), to_host.begin() + sent);
    }
    top.final();
    close(link);
    fprintf(stderr, "bridge: stopped by %%s after %%llu clocks in %%.2f s\n", why, cycle,
            seconds_since(t0));
    return 0;
}
"""


def build_bridge(spec, *, netlist=False):
    """Build the bridge program for a :class:`evohw.params.board.BoardSpec`; returns its path.
    ``netlist``: around the board's gate-level netlist (synth_ecp5 and the ECP5 cell models,
    :mod:`evohw.sim.toolchain.netlist`) instead of its RTL."""
    program, _ = verilate(DESIGNS["board_sim"], spec, kind="bridge", shared=False,
                          source=BRIDGE_SOURCE % dict(divisor=spec.divisor), netlist=netlist)
    return program


def start_bridge(program, *, port=0, max_cycles=None, max_seconds=None, accept_seconds=60):
    """Start the bridge program; returns ``(process, port)`` once it listens."""
    args = [str(program), "--port", str(port), "--accept-seconds", str(accept_seconds)]
    if max_cycles is not None:
        args += ["--max-cycles", str(max_cycles)]
    if max_seconds is not None:
        args += ["--max-seconds", str(max_seconds)]
    # In a session of its own, so that Ctrl-C at the terminal reaches only the host program,
    # which then stops the evolution over the link and ends the bridge itself.
    process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    line = process.stdout.readline()
    if not line.startswith("listening "):
        process.kill()
        _, err = process.communicate()
        raise RuntimeError(f"the simulated board did not start: {line.strip()} {err.strip()}")
    return process, int(line.split()[1])
