// Opens an SVR bag with @foxglove/rosbag2 (an independent rosbag2 reader) over sql.js, decodes
// every message with @foxglove/rosmsg2-serialization using the standard ROS 2 definitions of
// @foxglove/rosmsg-msgs-common, and compares them with the expectations the fixture wrote.
// Usage: node read_bag.js <bag.db3> <expected.json>; exit 0 when everything matches.
"use strict";
const fs = require("fs");
const initSqlJs = require("sql.js");
const { Rosbag2, parseQosProfiles } = require("@foxglove/rosbag2");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");
const { ros2humble } = require("@foxglove/rosmsg-msgs-common");

// The SqliteDb interface of @foxglove/rosbag2, implemented on sql.js (the same shape as
// Foxglove's own web adapter): plain SQL over rosbag2's documented schema.
class SqlJsDb {
  constructor(SQL, bytes) {
    this.db = new SQL.Database(bytes);
  }
  async open() {}
  async close() {
    this.db.close();
  }
  async readTopics() {
    const rows = this.db.exec("SELECT name, type, serialization_format, offered_qos_profiles FROM topics")[0];
    return (rows ? rows.values : []).map(([name, type, serializationFormat, qos]) => ({
      name,
      type,
      serializationFormat,
      offeredQosProfiles: qos ? parseQosProfiles(qos) : [],
    }));
  }
  async *readMessages(opts = {}) {
    const topics = await this.readTopics();
    const byId = new Map();
    const ids = this.db.exec("SELECT id, name FROM topics")[0];
    for (const [id, name] of ids ? ids.values : []) byId.set(id, topics.find((t) => t.name === name));
    const statement = this.db.prepare("SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id");
    while (statement.step()) {
      const [topicId, timestamp, data] = statement.get();
      const topic = byId.get(topicId);
      if (opts.topics && !opts.topics.includes(topic.name)) continue;
      const ns = BigInt(timestamp);
      yield { topic, timestamp: { sec: Number(ns / 1000000000n), nsec: Number(ns % 1000000000n) }, data };
    }
    statement.free();
  }
  async timeRange() {
    const [[min, max]] = this.db.exec("SELECT MIN(timestamp), MAX(timestamp) FROM messages")[0].values;
    const t = (v) => ({ sec: Math.floor(Number(v) / 1e9), nsec: Number(BigInt(v) % 1000000000n) });
    return [t(min), t(max)];
  }
  async messageCounts() {
    const counts = new Map();
    const rows = this.db.exec("SELECT t.name, COUNT(*) FROM messages m JOIN topics t ON m.topic_id = t.id GROUP BY t.name")[0];
    for (const [name, count] of rows ? rows.values : []) counts.set(name, count);
    return counts;
  }
}

function fail(message) {
  console.error("interop: " + message);
  process.exitCode = 1;
}

function definitionsFor(type) {
  // ros2humble is keyed "sensor_msgs/Imu" (no "/msg/"); the reader wants the root type first,
  // then every definition it may depend on.
  const key = type.replace("/msg/", "/");
  const root = ros2humble[key];
  if (!root) throw new Error("no standard ROS 2 definition for " + type);
  return [root, ...Object.values(ros2humble).filter((d) => d.name !== key)];
}

async function main() {
  const [bagPath, expectedPath] = process.argv.slice(2);
  const expected = JSON.parse(fs.readFileSync(expectedPath, "utf8"));
  const SQL = await initSqlJs();
  const database = new SqlJsDb(SQL, fs.readFileSync(bagPath));
  const bag = new Rosbag2([database]);
  await bag.open();

  const topics = await bag.readTopics();
  for (const want of expected.topics) {
    const got = topics.find((t) => t.name === want.name);
    if (!got) { fail("topic " + want.name + " missing"); continue; }
    if (got.type !== want.type) fail(want.name + ": type " + got.type + ", expected " + want.type);
    if (got.serializationFormat !== "cdr") fail(want.name + ": serialization " + got.serializationFormat);
    const reliability = got.offeredQosProfiles.length ? got.offeredQosProfiles[0].reliability : undefined;
    if (reliability !== want.reliability) fail(want.name + ": reliability " + reliability + ", expected " + want.reliability);
  }
  const counts = await bag.messageCounts();
  const readers = new Map();
  const seen = new Map();
  for await (const raw of bag.readMessages({ rawMessages: true })) {
    const type = raw.topic.type;
    if (!readers.has(type)) readers.set(type, new MessageReader(definitionsFor(type)));
    const value = readers.get(type).readMessage(raw.data);
    const index = seen.get(raw.topic.name) || 0;
    seen.set(raw.topic.name, index + 1);
    const want = expected.messages[raw.topic.name] && expected.messages[raw.topic.name][index];
    if (!want) continue;
    for (const [path, wantValue] of Object.entries(want)) {
      let got = value;
      for (const key of path.split(".")) got = got === undefined ? undefined : got[key];
      if (got && got.length !== undefined && typeof got !== "string") got = got.length;  // arrays: compare lengths
      const close = typeof wantValue === "number" ? Math.abs(Number(got) - wantValue) <= 1e-9 * Math.max(1, Math.abs(wantValue)) : got === wantValue;
      if (!close) fail(raw.topic.name + "[" + index + "]." + path + " = " + got + ", expected " + wantValue);
    }
  }
  for (const want of expected.topics) {
    if ((counts.get(want.name) || 0) !== want.count) fail(want.name + ": " + counts.get(want.name) + " messages, expected " + want.count);
    if ((seen.get(want.name) || 0) !== want.count) fail(want.name + ": read " + seen.get(want.name) + " messages");
  }
  // The metadata table (rosbag2 schema 3+): its newest row is what rosbag2 >= Iron decodes as the
  // file's BagMetadata, a YAML map with the version at the top (no rosbag2_bagfile_information).
  const total = expected.topics.reduce((sum, t) => sum + t.count, 0);
  const rows = database.db.exec("SELECT metadata_version, metadata FROM metadata ORDER BY id DESC LIMIT 1")[0];
  if (!rows) {
    fail("metadata table is empty");
  } else {
    const [version, text] = rows.values[0];
    if (version !== 5) fail("metadata row: metadata_version " + version + ", expected 5");
    if (!/^version: 5$/m.test(text) || /rosbag2_bagfile_information/.test(text)) fail("metadata row is not a version 5 BagMetadata map:\n" + text);
    if (!new RegExp("^message_count: " + total + "$", "m").test(text)) fail("metadata row does not count " + total + " messages:\n" + text);
    for (const want of expected.topics) {
      if (!text.includes("name: " + want.name)) fail("metadata row lacks topic " + want.name);
    }
  }
  await bag.close();
  if (process.exitCode) return;
  console.log("interop: " + expected.topics.map((t) => t.name + " " + t.count).join(", ") + ": all decoded fields equal");
}

main().catch((error) => {
  console.error("interop: " + (error.stack || error));
  process.exitCode = 1;
});
