"""Slow clients against `octree-graph serve` (bench/load/serve_load.sh): T connections trickle
request headers a byte every 0.2 s, U send a body shorter than their Content-Length and stop.
Each must be closed by the server within LIMIT + 5 s. Prints JSON; exits 1 when one is not."""
import argparse, json, socket, sys, threading, time

p = argparse.ArgumentParser()
p.add_argument("port", type=int)
p.add_argument("--trickle", type=int, default=50)
p.add_argument("--unfinished", type=int, default=20)
p.add_argument("--limit", type=float, default=30.0, help="the server's connection_timeout_s")
p.add_argument("--seconds", type=float, default=30.0, help="how long to keep opening slow clients")
a = p.parse_args()
deadline = a.limit + 5.0
closed = {"trickle": [], "unfinished": []}
lock = threading.Lock()

def trickle():
    s = socket.create_connection(("127.0.0.1", a.port))
    s.setblocking(False)
    text = b"GET /api/graph HTTP/1.1\r\nHost: x\r\nX-Slow: " + b"a" * 10000
    t0, i = time.time(), 0
    while time.time() - t0 < deadline + 5:
        try:
            s.send(text[i % len(text):i % len(text) + 1]); i += 1
            if s.recv(512) == b"": break
        except BlockingIOError:
            pass
        except OSError:
            break
        time.sleep(0.2)
    with lock: closed["trickle"].append(time.time() - t0)
    s.close()

def unfinished():
    s = socket.create_connection(("127.0.0.1", a.port))
    s.sendall(b"POST /api/query HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
              b"Content-Length: 1000\r\n\r\n{\"text\": \"")
    s.settimeout(deadline + 5)
    t0 = time.time()
    try:
        while s.recv(512): pass
    except OSError:
        pass
    with lock: closed["unfinished"].append(time.time() - t0)
    s.close()

threads = [threading.Thread(target=trickle) for _ in range(a.trickle)]
threads += [threading.Thread(target=unfinished) for _ in range(a.unfinished)]
for i, t in enumerate(threads):
    t.start()
    time.sleep(min(a.seconds / 2, 5.0) / len(threads))
for t in threads: t.join()
out = {"trickle": a.trickle, "unfinished": a.unfinished,
       "trickle_closed_max_s": max(closed["trickle"] or [0]),
       "unfinished_closed_max_s": max(closed["unfinished"] or [0])}
print(json.dumps(out))
sys.exit(0 if max(out["trickle_closed_max_s"], out["unfinished_closed_max_s"]) <= deadline else 1)
