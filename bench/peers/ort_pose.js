// The peer of `pmf-bench --peers` (bench/peers.h): the pose network on
// onnxruntime-node's CPU backend, timed run by run, driven over stdin/stdout.
//
//   node ort_pose.js ONNXRUNTIME_NODE_DIR MODEL.onnx INPUT.f32 HEIGHT WIDTH THREADS SPIN OUT_DIR
//
// INPUT.f32: the network input as raw little-endian float32, NCHW [1, 3, HEIGHT,
// WIDTH], already normalised as pmf feeds its own network (x / 127.5 - 1, RGB).
// SPIN: 1 = onnxruntime's default, its pool threads spin-wait for work; 0 =
// they sleep (session.intra_op.allow_spinning), which a busy machine rewards.
// After loading and 10 warm-up runs it writes each output of one run to
// OUT_DIR/<output name>.f32 (raw float32, NCHW) and prints
//   ready <onnxruntime version> <output names, space separated>
// then, for each line "run K" it reads, runs the session K times and prints
//   ms <t1> <t2> ... <tK>
// (each the wall time of one awaited session.run, process.hrtime, [ms]). It
// exits at "quit" or at the end of stdin. Errors go to stderr, exit code 1.
'use strict';

const fs = require('node:fs');
const path = require('node:path');
const readline = require('node:readline');

// Warm-up runs before the first timing: onnxruntime allocates its arena and
// picks kernels in the first runs.
const kWarmUpRuns = 10;

function parseArguments(argv) {
  if (argv.length !== 8 || !['0', '1'].includes(argv[6])) {
    throw new Error('usage: ort_pose.js ONNXRUNTIME_NODE_DIR MODEL INPUT HEIGHT WIDTH THREADS SPIN(0|1) OUT_DIR');
  }
  const [moduleDir, model, input, height, width, threads, spin, outDir] = argv;
  return {moduleDir, model, input, height: +height, width: +width, threads: +threads, spin, outDir};
}

function readInput(file, height, width) {
  const bytes = fs.readFileSync(file);
  const expected = 3 * height * width * 4;
  if (bytes.length !== expected) {
    throw new Error(`${file} has ${bytes.length} bytes, expected ${expected} (1x3x${height}x${width} float32)`);
  }
  // Copied into an aligned buffer of its own: a Buffer may sit at any offset of a shared pool.
  return new Float32Array(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.length));
}

async function timeRuns(session, feeds, runs) {
  const times = [];
  for (let i = 0; i < runs; ++i) {
    const start = process.hrtime.bigint();
    await session.run(feeds);
    times.push(Number(process.hrtime.bigint() - start) / 1e6);
  }
  return times;
}

function writeOutputs(outputs, outDir) {
  for (const [name, tensor] of Object.entries(outputs)) {
    const data = tensor.data;
    fs.writeFileSync(path.join(outDir, `${name}.f32`),
                     Buffer.from(data.buffer, data.byteOffset, data.byteLength));
  }
}

async function main() {
  const options = parseArguments(process.argv.slice(2));
  const ort = require(options.moduleDir);
  // One inter-op thread, sequential execution: the network is a chain, and
  // intraOpNumThreads is the thread count compared with pmf's.
  const session = await ort.InferenceSession.create(options.model, {
    intraOpNumThreads: options.threads,
    interOpNumThreads: 1,
    executionMode: 'sequential',
    graphOptimizationLevel: 'all',
    extra: {session: {intra_op: {allow_spinning: options.spin}}},
  });
  const image = new ort.Tensor('float32', readInput(options.input, options.height, options.width),
                               [1, 3, options.height, options.width]);
  const feeds = {[session.inputNames[0]]: image};
  await timeRuns(session, feeds, kWarmUpRuns);
  writeOutputs(await session.run(feeds), options.outDir);
  process.stdout.write(`ready ${ort.env.versions.common} ${session.outputNames.join(' ')}\n`);

  const lines = readline.createInterface({input: process.stdin});
  for await (const line of lines) {
    const [command, count] = line.trim().split(/\s+/);
    if (command === 'quit') break;
    if (command !== 'run' || !(+count > 0)) throw new Error(`unknown command: ${line}`);
    const times = await timeRuns(session, feeds, +count);
    process.stdout.write(`ms ${times.map((t) => t.toFixed(4)).join(' ')}\n`);
  }
}

main().catch((error) => {
  process.stderr.write(`ort_pose.js: ${error.message}\n`);
  process.exit(1);
});
