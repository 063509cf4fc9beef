#!/usr/bin/env python3
"""Latency of POST /api/responses against a running `plavis serve` (docs/EXPERIMENT.md,
"Measured"): N participants at once, each answering up to TRIALS trials as fast as it can.

    plavis serve exp --port 8080 &
    scripts/experiment-latency.py 8080 30 10

The participants are created as simulated (ids sim-...), so that they are labelled in the log.
"""
import http.client
import json
import sys
import threading
import time


def main():
    port, trials, clients = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
    latencies = []
    lock = threading.Lock()

    def run():
        c = http.client.HTTPConnection("127.0.0.1", port)
        c.request("POST", "/api/participants", json.dumps({"simulated": True}),
                  {"Content-Type": "application/json"})
        token = json.loads(c.getresponse().read())["token"]
        headers = {"Authorization": "Bearer " + token, "Content-Type": "application/json"}
        for _ in range(trials):
            c.request("GET", "/api/next", headers=headers)
            nxt = json.loads(c.getresponse().read())
            if nxt["done"]:
                break
            body = json.dumps({"session": nxt["session"], "trial": nxt["trial"], "response": "b",
                               "rt_ms": 800, "presented_at": "2026-12-13T16:40:00.000Z",
                               "answered_at": "2026-12-13T16:40:00.800Z"})
            t = time.perf_counter()
            c.request("POST", "/api/responses", body, headers)
            r = c.getresponse()
            r.read()
            dt = (time.perf_counter() - t) * 1e3
            if r.status != 200:
                raise SystemExit(f"submit answered {r.status}")
            with lock:
                latencies.append(dt)

    threads = [threading.Thread(target=run) for _ in range(clients)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    latencies.sort()
    q = lambda p: latencies[min(len(latencies) - 1, int(p * len(latencies)))]
    print(f"{clients} participants, {len(latencies)} submits: median {q(.5):.2f} ms, "
          f"p99 {q(.99):.2f} ms, max {latencies[-1]:.2f} ms")


if __name__ == "__main__":
    main()
