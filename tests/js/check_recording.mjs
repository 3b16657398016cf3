// Read an aris recording with Foxglove's own libraries only (no aris code), as Foxglove does:
// @mcap/core's indexed reader (zstd chunks through @foxglove/wasm-zstd), every schema parsed
// by @foxglove/rosmsg, every message decoded by @foxglove/rosmsg2-serialization.
//
//   node check_recording.mjs RECORDING.mcap LAYOUT.json [VARIABLE=VALUE ...]
//
// Checks, and exits 1 naming the first failure: every schema parses; every message decodes
// with no byte left over and encodes back to the same bytes; every message's log and
// publish time are the time of the data it carries (the run header's start plus the
// message's t_s, each element of a batch of that second, a solution's scan centre within
// it, an image's own timestamp); the images decode to width x height 32-bit pixels; every
// path of the layout's panels names fields of its topic's schema down to a number, and gives
// a number in some message (with the layout's global variables, or those given after the
// layout); its image panels' topics are recorded images. Prints a JSON summary for
// tests/foxglove.rs.
import { readFileSync } from "node:fs";
import { open } from "node:fs/promises";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const { McapIndexedReader } = require("@mcap/core");
const { parse: parseMessageDefinition } = require("@foxglove/rosmsg");
const { MessageReader, MessageWriter } = require("@foxglove/rosmsg2-serialization");
const zstd = require("@foxglove/wasm-zstd");

function fail(what) {
  console.error(`check_recording: ${what}`);
  process.exit(1);
}

let handle;

async function reader(path) {
  handle = await open(path, "r");
  const size = BigInt((await handle.stat()).size);
  const readable = {
    size: async () => size,
    read: async (offset, length) => {
      const buffer = new Uint8Array(Number(length));
      await handle.read(buffer, 0, Number(length), Number(offset));
      return buffer;
    },
  };
  await zstd.isLoaded;
  return McapIndexedReader.Initialize({
    readable,
    decompressHandlers: { zstd: (data, size) => zstd.decompress(data, Number(size)) },
  });
}

// The data time of a decoded message, in seconds since the observation start; null for a
// message whose stamp is its own absolute timestamp (an image).
function dataSecond(topic, type, m) {
  const whole = (s) => BigInt(s);
  switch (type) {
    case "aris/msg/StationSample":
    case "aris/msg/ImageResult":
      return whole(m.t_s);
    case "aris/msg/FringeBatch":
    case "aris/msg/CalibratedBatch":
      if (m.fringes.length === 0) fail(`${topic}: an empty batch`);
      for (const f of m.fringes) {
        if (f.t_s !== m.t_s) fail(`${topic} seq ${m.seq}: a fringe of ${f.t_s} s in the batch of ${m.t_s} s`);
      }
      return whole(m.t_s);
    case "aris/msg/SolutionBatch":
      if (m.solutions.length === 0) fail(`${topic}: an empty batch`);
      for (const s of m.solutions) {
        if (Math.floor(s.t_centre_s) !== m.t_s) {
          fail(`${topic} seq ${m.seq}: a solution centred at ${s.t_centre_s} s in the batch of ${m.t_s} s`);
        }
      }
      return whole(m.t_s);
    case "foxglove_msgs/msg/RawImage":
      return null;
    default:
      fail(`${topic}: unexpected type ${type}`);
  }
}

// Evaluate a Foxglove message path (the subset the layout uses: `.field`, `[n]`, `[:]`,
// `{field==value}` with a number, a quoted string or a $variable) on one message.
function evaluate(path, message, variables) {
  let values = [message];
  const re = /\.([A-Za-z_][A-Za-z0-9_]*)|\[(\d+|:)\]|\{([A-Za-z_][A-Za-z0-9_]*)==("[^"]*"|-?[0-9.]+|\$[A-Za-z_]+)\}/gy;
  let rest = path;
  re.lastIndex = 0;
  let m;
  while (re.lastIndex < rest.length && (m = re.exec(rest)) !== null) {
    if (m[1] !== undefined) {
      values = values.filter((v) => v !== null && typeof v === "object" && m[1] in v).map((v) => v[m[1]]);
    } else if (m[2] === ":") {
      values = values.flatMap((v) => (Array.isArray(v) || ArrayBuffer.isView(v) ? Array.from(v) : []));
    } else if (m[2] !== undefined) {
      values = values.map((v) => (v == null ? undefined : v[Number(m[2])])).filter((v) => v !== undefined);
    } else {
      let want = m[4];
      if (want.startsWith("$")) {
        if (!(want.slice(1) in variables)) fail(`${path}: no global variable ${want}`);
        want = variables[want.slice(1)];
      } else if (want.startsWith('"')) {
        want = want.slice(1, -1);
      } else {
        want = Number(want);
      }
      values = values.filter((v) => v !== null && typeof v === "object" && v[m[3]] === want);
    }
  }
  if (re.lastIndex !== rest.length && rest.length > 0) {
    fail(`layout path ${path}: cannot read it from position ${re.lastIndex}`);
  }
  return values.filter((v) => typeof v === "number" && Number.isFinite(v));
}

const NUMERIC = new Set(["bool", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
  "uint64", "float32", "float64", "byte", "char"]);

// Walk a message path (after its topic) through the parsed schema: every field must exist
// (not a constant), slices and indices only on arrays, filters on primitive fields of an
// element, and the path must end at a single number.
function checkFields(path, definitions) {
  const byName = new Map(definitions.slice(1).map((d) => [d.name, d]));
  let type = definitions[0];
  let primitive = null;
  let array = false;
  const re = /\.([A-Za-z_][A-Za-z0-9_]*)|\[(\d+|:)\]|\{([A-Za-z_][A-Za-z0-9_]*)==[^}]*\}/gy;
  let m;
  while (re.lastIndex < path.length && (m = re.exec(path)) !== null) {
    if (m[1] !== undefined) {
      if (array || type === null) fail(`layout path ${path}: .${m[1]} of a non-message`);
      const f = type.definitions.find((d) => d.name === m[1] && !d.isConstant);
      if (!f) fail(`layout path ${path}: no field ${m[1]} in ${type.name ?? "the message"}`);
      array = f.isArray === true;
      if (f.isComplex) {
        type = byName.get(f.type);
        if (!type) fail(`layout path ${path}: no definition of ${f.type}`);
        primitive = null;
      } else {
        type = null;
        primitive = f.type;
      }
    } else if (m[2] !== undefined) {
      if (!array) fail(`layout path ${path}: [${m[2]}] of a non-array`);
      array = false;
    } else {
      const f = array || type === null ? undefined : type.definitions.find((d) => d.name === m[3] && !d.isConstant);
      if (!f || f.isComplex || f.isArray) fail(`layout path ${path}: cannot filter on ${m[3]}`);
    }
  }
  if (re.lastIndex !== path.length || m === null) fail(`layout path ${path}: cannot read it`);
  if (array || !NUMERIC.has(primitive)) fail(`layout path ${path}: does not end at a number`);
}

function layoutPaths(layout) {
  const plots = [];
  const images = [];
  const topics = [];
  for (const [id, config] of Object.entries(layout.configById)) {
    if (id.startsWith("Plot!")) {
      for (const p of config.paths) plots.push(p.value);
    } else if (id.startsWith("Image!")) {
      images.push(config.imageMode.imageTopic);
    } else if (id.startsWith("RawMessages!")) {
      topics.push(config.topicPath);
    } else if (!id.startsWith("Tab!")) {
      fail(`layout: unexpected panel ${id}`);
    }
  }
  return { plots, images, topics };
}

async function main() {
  const [path, layoutPath, ...overrides] = process.argv.slice(2);
  const layout = JSON.parse(readFileSync(layoutPath, "utf8"));
  const variables = { ...(layout.globalVariables ?? {}) };
  for (const o of overrides) {
    const [name, value] = o.split("=");
    if (!(name in variables)) fail(`${o}: the layout has no variable ${name}`);
    variables[name] = value;
  }
  const { plots, images, topics } = layoutPaths(layout);
  const r = await reader(path);
  let runHeader;
  for await (const meta of r.readMetadata({ name: "aris.run_header" })) {
    runHeader = JSON.parse(meta.metadata.get("json"));
  }
  if (!runHeader) fail("no aris.run_header metadata");
  // The start as the header writes it, "2007-01-02T04:00:00 UTC" (whole seconds here).
  const startMs = Date.parse(runHeader.start_utc.replace(/ UTC$/, "Z"));
  if (!Number.isInteger(startMs)) fail(`run header start_utc ${runHeader.start_utc} does not parse`);
  const epochNs = BigInt(startMs) * 1000000n;
  const decoders = new Map();
  for (const [id, schema] of r.schemasById) {
    const text = new TextDecoder().decode(schema.data);
    let definitions;
    try {
      definitions = parseMessageDefinition(text, { ros2: true });
    } catch (e) {
      fail(`schema ${schema.name} does not parse: ${e}`);
    }
    decoders.set(id, {
      name: schema.name,
      definitions,
      reader: new MessageReader(definitions),
      writer: new MessageWriter(definitions),
      constants: definitions[0].definitions.filter((d) => d.isConstant).length,
    });
  }
  const channels = new Map([...r.channelsById].map(([id, c]) => [id, c]));
  for (const p of plots) {
    const channel = [...channels.values()].find((c) => p.startsWith(`${c.topic}.`));
    if (!channel) fail(`layout path ${p}: no topic of the recording`);
    checkFields(p.slice(channel.topic.length), decoders.get(channel.schemaId).definitions);
  }
  const counts = {};
  const hits = new Map(plots.map((p) => [p, 0]));
  const imageSizes = {};
  let messages = 0;
  for await (const record of r.readMessages()) {
    const channel = channels.get(record.channelId);
    const d = decoders.get(channel.schemaId);
    const topic = channel.topic;
    let m;
    try {
      m = d.reader.readMessage(record.data);
    } catch (e) {
      fail(`${topic} message ${record.sequence} does not decode: ${e}`);
    }
    if (d.reader.lastReadHadTrailingBytes() || d.reader.lastReadByteLength() !== record.data.byteLength) {
      fail(`${topic} message ${record.sequence}: ${record.data.byteLength - d.reader.lastReadByteLength()} bytes left over`);
    }
    const again = d.writer.writeMessage(m);
    if (Buffer.compare(Buffer.from(again), Buffer.from(record.data)) !== 0) {
      fail(`${topic} message ${record.sequence}: does not encode back to its bytes`);
    }
    const second = dataSecond(topic, d.name, m);
    const expected =
      second === null
        ? BigInt(m.timestamp.sec) * 1000000000n + BigInt(m.timestamp.nanosec)
        : epochNs + second * 1000000000n;
    if (record.logTime !== expected || record.publishTime !== expected) {
      fail(`${topic} message ${record.sequence}: log time ${record.logTime}, data time ${expected}`);
    }
    if (d.name === "foxglove_msgs/msg/RawImage") {
      if (m.encoding !== "32FC1" || m.step !== m.width * 4 || m.data.length !== m.height * m.step) {
        fail(`${topic}: ${m.width} x ${m.height} ${m.encoding} with ${m.data.length} bytes`);
      }
      imageSizes[topic] = [m.width, m.height, m.data.length];
    }
    for (const p of plots) {
      if (p.startsWith(`${topic}.`) && evaluate(p.slice(topic.length), m, variables).length > 0) {
        hits.set(p, hits.get(p) + 1);
      }
    }
    counts[topic] = (counts[topic] ?? 0) + 1;
    messages += 1;
  }
  for (const [p, n] of hits) {
    if (n === 0) fail(`layout path ${p}: no message of the recording gives it a number`);
  }
  for (const topic of images) {
    if (!(topic in imageSizes)) fail(`layout image topic ${topic}: no image recorded there`);
  }
  for (const topic of topics) {
    if (!(topic in counts)) fail(`layout topic ${topic}: not in the recording`);
  }
  const schemas = Object.fromEntries([...decoders.values()].map((d) => [d.name, d.constants]));
  await handle.close();
  console.log(JSON.stringify({ messages, counts, schemas, image_sizes: imageSizes, layout_paths: Object.fromEntries(hits) }));
}

main().catch((e) => fail(e.stack ?? String(e)));
