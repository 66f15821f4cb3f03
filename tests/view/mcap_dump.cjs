// node mcap_dump.cjs RUN.mcap OUT.jsonl: reads an MCAP file with @mcap/core's indexed reader
// (through @mcap/nodejs's FileHandleReadable: the summary, the chunk indexes, the chunks) and,
// as a second opinion, with its stream reader (every record in file order). OUT's first line:
// {"header", "channels": [{id, topic, messageEncoding, schemaName, schemaEncoding, schema}],
// "statistics", "stream_counts": {topic: n}}; then one line per message of the indexed reader,
// in log-time order: {"topic", "sequence", "log_time_ns", "publish_time_ns", "data"}.
"use strict";
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { FileHandleReadable } = require("@mcap/nodejs");
const fs = require("fs");

async function main() {
  const [path, outPath] = process.argv.slice(2);
  const handle = await fs.promises.open(path, "r");
  const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(handle) });
  const channels = [];
  for (const [id, ch] of reader.channelsById) {
    const schema = reader.schemasById.get(ch.schemaId);
    channels.push({
      id, topic: ch.topic, messageEncoding: ch.messageEncoding,
      schemaName: schema.name, schemaEncoding: schema.encoding,
      schema: new TextDecoder().decode(schema.data),
    });
  }
  const stats = reader.statistics;
  const statistics = stats && {
    messageCount: stats.messageCount.toString(),
    channelCount: stats.channelCount,
    chunkCount: stats.chunkCount,
    channelMessageCounts: Object.fromEntries(
      [...stats.channelMessageCounts].map(([id, n]) => [reader.channelsById.get(id).topic,
                                                       n.toString()])),
  };
  // The stream reader: every record from the start, no index used.
  const streamCounts = {};
  const stream = new McapStreamReader({ validateCrcs: true });
  stream.append(await fs.promises.readFile(path));
  const streamTopics = new Map();
  for (let rec; (rec = stream.nextRecord()) !== undefined;) {
    if (rec.type === "Channel") streamTopics.set(rec.id, rec.topic);
    if (rec.type === "Message") {
      const t = streamTopics.get(rec.channelId);
      streamCounts[t] = (streamCounts[t] || 0) + 1;
    }
  }
  if (!stream.done()) throw new Error("the stream reader did not reach the end magic");
  const out = fs.createWriteStream(outPath);
  out.write(JSON.stringify({ header: reader.header, channels, statistics,
                             stream_counts: streamCounts }) + "\n");
  const decoder = new TextDecoder();
  let n = 0;
  for await (const m of reader.readMessages()) {
    const line = JSON.stringify({
      topic: reader.channelsById.get(m.channelId).topic, sequence: m.sequence,
      log_time_ns: m.logTime.toString(), publish_time_ns: m.publishTime.toString(),
      data: decoder.decode(m.data),
    }) + "\n";
    if (!out.write(line)) await new Promise((r) => out.once("drain", r));
    ++n;
  }
  await new Promise((r) => out.end(r));
  await handle.close();
  console.log(`mcap_dump: ${n} messages on ${channels.length} channels`);
}
main().catch((e) => { console.error(`mcap_dump: ${e.stack || e}`); process.exit(1); });
