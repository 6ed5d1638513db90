#!/usr/bin/python3
"""Misbehaving clients of `apiary-station serve` (tests/station/station_test.sh serve).

Usage: bad_clients.py PORT
One that connects and closes; one that sends garbage instead of HTTP; one that never finishes
its request (half-open); one that sends garbage after the WebSocket handshake; and one that
opens the WebSocket with a tiny receive buffer and never reads (a slow reader: the server must
drop it rather than queue for it; the test checks the server's log). Prints one line per client
once the first four are done; the slow reader stays until the process is killed (or 90 s).
"""
import base64
import os
import socket
import sys
import threading
import time

PORT = int(sys.argv[1])


def conn(rcvbuf=None):
    s = socket.socket()
    if rcvbuf:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
    s.connect(("127.0.0.1", PORT))
    return s


def closed_within(s, seconds):
    """How long until the server closed the connection (reading everything it sends), or
    None if it did not within `seconds`."""
    s.settimeout(seconds)
    t0 = time.time()
    try:
        while s.recv(65536):
            if time.time() - t0 > seconds:
                return None
        return time.time() - t0
    except socket.timeout:
        return None
    except ConnectionResetError:
        return time.time() - t0


def upgrade(s):
    key = base64.b64encode(os.urandom(16)).decode()
    s.sendall(("GET /ws HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n"
               "Connection: Upgrade\r\n"
               f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
    head = b""
    while b"\r\n\r\n" not in head:
        c = s.recv(1)
        if not c:
            raise RuntimeError("closed during the handshake")
        head += c
    if b" 101 " not in head.split(b"\r\n")[0]:
        raise RuntimeError(f"no upgrade: {head[:80]!r}")


def verdict(t):
    return "closed after %.1f s" % t if t is not None else "NOT closed"


def connect_close():
    conn().close()
    return "ok"


def garbage():
    s = conn()
    s.sendall(os.urandom(4096))
    return verdict(closed_within(s, 15))


def half_open():
    s = conn()
    s.sendall(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n")  # never finished
    return verdict(closed_within(s, 20))


def ws_garbage():
    s = conn()
    upgrade(s)
    s.sendall(b"\xff" * 64 + os.urandom(1024))  # not a WebSocket frame
    return verdict(closed_within(s, 15))


def slow_reader():
    s = conn(rcvbuf=4096)
    upgrade(s)
    time.sleep(90)  # never reads
    s.close()
    return "slept"


def main():
    results = {}

    def run(name, f):
        try:
            results[name] = f()
        except Exception as e:  # reported, not raised: the test reads the lines
            results[name] = f"error {e!r}"

    clients = (("connect-close", connect_close), ("garbage", garbage), ("half-open", half_open),
               ("ws-garbage", ws_garbage), ("slow-reader", slow_reader))
    threads = [threading.Thread(target=run, args=c, daemon=True) for c in clients]
    for t in threads:
        t.start()
    for t in threads[:4]:
        t.join()
    for name, _ in clients[:4]:
        print(f"{name}: {results[name]}", flush=True)
    threads[4].join()


if __name__ == "__main__":
    main()
