-- wrk script: a mix of the viewer's API calls (GET /api/graph, POST /api/query, POST /api/plan)
-- with every answer's status counted; done() prints one JSON line for bench/load/serve_load.sh.
local requests = {
  wrk.format("GET", "/api/graph"),
  wrk.format("POST", "/api/query", {["Content-Type"] = "application/json"},
             '{"text": "the chair closest to the table", "top_k": 3}'),
  wrk.format("POST", "/api/plan", {["Content-Type"] = "application/json"},
             '{"from": [1.0, 1.0, 0.0], "to_query": "the chair"}'),
  wrk.format("POST", "/api/query", {["Content-Type"] = "application/json"}, '{"text": 12}'),   -- 400
}
local weights = {4, 4, 2, 1}
local schedule = {}
for i, w in ipairs(weights) do for _ = 1, w do schedule[#schedule + 1] = i end end

local threads = {}
function setup(thread)
  thread:set("id", #threads + 1)
  table.insert(threads, thread)
end
function init(args)
  counter = id
  statuses = {}
end
function request()
  counter = counter + 1
  return requests[schedule[(counter % #schedule) + 1]]
end
function response(status, headers, body)
  statuses[status] = (statuses[status] or 0) + 1
end
function done(summary, latency, requests_)
  local merged = {}
  for _, t in ipairs(threads) do
    for code, n in pairs(t:get("statuses")) do merged[code] = (merged[code] or 0) + n end
  end
  local codes = {}
  for code, n in pairs(merged) do codes[#codes + 1] = string.format('"%d": %d', code, n) end
  io.write(string.format(
    'LOAD {"requests": %d, "seconds": %.3f, "connect_errors": %d, "read_errors": %d, "write_errors": %d, ' ..
    '"timeouts": %d, "non_2xx_3xx": %d, "p50_ms": %.3f, "p90_ms": %.3f, "p99_ms": %.3f, "max_ms": %.3f, ' ..
    '"statuses": {%s}}\n',
    summary.requests, summary.duration / 1e6, summary.errors.connect, summary.errors.read,
    summary.errors.write, summary.errors.timeout, summary.errors.status,
    latency:percentile(50) / 1e3, latency:percentile(90) / 1e3, latency:percentile(99) / 1e3,
    latency.max / 1e3, table.concat(codes, ", ")))
end
