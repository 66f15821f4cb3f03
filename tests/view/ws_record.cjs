// node ws_record.cjs URL OUT.jsonl TIMEOUT_S: a Foxglove WebSocket client (@foxglove/ws-protocol's
// FoxgloveClient over the `ws` package) that subscribes to every channel the server advertises
// and records what it receives, until the server closes the connection or TIMEOUT_S pass.
// OUT's first line: {"serverInfo": ..., "channels": [advertised channels]}; then one line per
// message: {"topic", "subscription", "log_time_ns" (string), "rx_ms" (wall clock of receipt
// [ms]), "data" (the payload as text)}.
// Exit 0 when it was connected and the server closed, 3 on a timeout, 1 on an error.
"use strict";
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const fs = require("fs");

const [url, outPath, timeoutS] = process.argv.slice(2);
const out = fs.createWriteStream(outPath);
const client = new FoxgloveClient({
  ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]),
});
const topics = new Map();  // subscription id -> topic
const decoder = new TextDecoder();
let serverInfo = null;
let advertised = false;
const counts = {};

client.on("serverInfo", (info) => { serverInfo = info; });
client.on("advertise", (channels) => {
  out.write(JSON.stringify({ serverInfo, channels }) + "\n");
  advertised = true;
  for (const ch of channels) topics.set(client.subscribe(ch.id), ch.topic);
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const topic = topics.get(subscriptionId);
  counts[topic] = (counts[topic] || 0) + 1;
  out.write(JSON.stringify({
    topic, subscription: subscriptionId, log_time_ns: timestamp.toString(),
    rx_ms: performance.timeOrigin + performance.now(), data: decoder.decode(data),
  }) + "\n");
});
const finish = (code, why) => {
  console.log(`ws_record: ${why}; received ${JSON.stringify(counts)}`);
  out.end(() => process.exit(code));
};
client.on("error", (e) => finish(1, `error: ${e && e.message ? e.message : e}`));
client.on("close", () => finish(advertised ? 0 : 1, "the server closed the connection"));
setTimeout(() => finish(3, `no close within ${timeoutS} s`), Number(timeoutS) * 1000);
