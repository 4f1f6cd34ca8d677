-- wrk script for bench/http.py: POST one JSON body (or, without a file, GET) (read from the file named by the
-- script's first argument, `wrk ... -s post.lua URL -- BODY.json`) to the URL's path on
-- every request, count the responses that are not 2xx, and print the run's figures as
-- machine-readable lines from done(): "ssp KEY VALUE" (latencies in microseconds) and the
-- latency distribution as "ssp_hist MICROSECONDS COUNT".

local threads = {}

function setup(thread)
  table.insert(threads, thread)
end

function init(args)
  -- no body file: GET the URL (bench/http.py's floor run against /livez)
  if args[1] ~= nil then
    local f = assert(io.open(args[1], "rb"))
    local body = f:read("*a")
    f:close()
    wrk.method = "POST"
    wrk.body = body
    wrk.headers["Content-Type"] = "application/json"
  end
  responses = 0
  non2xx = 0
end

function response(status, headers, body)
  responses = responses + 1
  if status < 200 or status > 299 then
    non2xx = non2xx + 1
  end
end

function done(summary, latency, requests)
  local total_responses, total_non2xx = 0, 0
  for _, t in ipairs(threads) do
    total_responses = total_responses + t:get("responses")
    total_non2xx = total_non2xx + t:get("non2xx")
  end
  local e = summary.errors
  local out = {
    {"requests", summary.requests},
    {"duration_us", summary.duration},
    {"bytes", summary.bytes},
    {"responses", total_responses},
    {"non2xx", total_non2xx},
    {"errors_status", e.status},
    {"errors_connect", e.connect},
    {"errors_read", e.read},
    {"errors_write", e.write},
    {"errors_timeout", e.timeout},
    {"latency_min_us", latency.min},
    {"latency_mean_us", latency.mean},
    {"latency_max_us", latency.max},
    {"latency_stdev_us", latency.stdev},
  }
  for _, p in ipairs({50, 75, 90, 99, 99.9}) do
    table.insert(out, {"latency_p" .. p .. "_us", latency:percentile(p)})
  end
  for _, kv in ipairs(out) do
    io.write(string.format("ssp %s %.1f\n", kv[1], kv[2]))
  end
  -- the whole distribution (value in us, count), as wrk holds it: after its correction
  -- for coordinated omission, which bench/http.py undoes for per-request figures
  for i = 1, #latency do
    local value, count = latency(i)
    io.write(string.format("ssp_hist %d %d\n", value, count))
  end
end
