#!/usr/bin/python3
"""A slow link for tests: a TCP forwarder that holds every chunk it relays for a delay.

  delay_forwarder.py --listen HOST:PORT --to HOST:PORT --delay-ms MS

Each accepted connection gets its own upstream connection to --to; both directions are
relayed, every chunk sent on only once MS milliseconds have passed since it was read (so
the link adds MS to each direction's latency without limiting its throughput). PORT 0
takes a free port; the first line printed is "forwarding on HOST:PORT to HOST:PORT". An
end that closes is passed on (shutdown of the write side), an upstream that refuses closes
the client's connection, so clients reconnect as they would to the server itself.
SIGTERM or SIGINT: prints "forwarded N connections, U bytes up, D bytes down" and exits 0.
"""

import argparse
import collections
import signal
import socket
import sys
import threading
import time


class Counters:
    def __init__(self):
        self.lock = threading.Lock()
        self.connections = 0
        self.up = 0
        self.down = 0

    def add(self, field, n):
        with self.lock:
            setattr(self, field, getattr(self, field) + n)


def relay(src, dst, delay, counters, field):
    """src -> dst, each chunk held `delay` s; dst's write side shut at src's end."""
    queue = collections.deque()
    cv = threading.Condition()

    def send():
        while True:
            with cv:
                while not queue:
                    cv.wait()
                due, chunk = queue.popleft()
            wait = due - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            if chunk is None:
                break
            try:
                dst.sendall(chunk)
            except OSError:
                break
            counters.add(field, len(chunk))
        try:
            dst.shutdown(socket.SHUT_WR)
        except OSError:
            pass

    sender = threading.Thread(target=send, daemon=True)
    sender.start()
    while True:
        try:
            chunk = src.recv(65536)
        except OSError:
            chunk = b""
        with cv:
            queue.append((time.monotonic() + delay, chunk or None))
            cv.notify()
        if not chunk:
            break
    sender.join()


def serve(client, upstream_address, delay, counters):
    try:
        upstream = socket.create_connection(upstream_address, timeout=10)
        upstream.settimeout(None)
    except OSError:
        client.close()
        return
    counters.add("connections", 1)
    for s in (client, upstream):
        s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    up = threading.Thread(target=relay, args=(client, upstream, delay, counters, "up"),
                          daemon=True)
    up.start()
    relay(upstream, client, delay, counters, "down")
    up.join()
    client.close()
    upstream.close()


def address(text):
    host, _, port = text.rpartition(":")
    return host, int(port)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--listen", type=address, required=True)
    parser.add_argument("--to", type=address, required=True)
    parser.add_argument("--delay-ms", type=int, required=True)
    args = parser.parse_args()
    if args.delay_ms < 0:
        parser.error("--delay-ms must be 0 or more")
    counters = Counters()

    def stop(signum, frame):
        with counters.lock:
            print(f"forwarded {counters.connections} connections, {counters.up} bytes up, "
                  f"{counters.down} bytes down", flush=True)
        sys.exit(0)

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    listener = socket.create_server(args.listen)
    host, port = listener.getsockname()[:2]
    print(f"forwarding on {host}:{port} to {args.to[0]}:{args.to[1]}", flush=True)
    while True:
        client, _ = listener.accept()
        threading.Thread(target=serve, args=(client, args.to, args.delay_ms / 1000, counters),
                         daemon=True).start()


if __name__ == "__main__":
    main()
