// The pose network on onnxruntime-node, node by node (docs/pose-network.md):
// onnxruntime's own profiler (session option enableProfiling) over RUNS runs
// of a random input, then per node its op, output shape and median kernel
// time [ms], as CSV on stdout, and the median of the whole runs.
//
//   node tools/ort_pose_profile.js ONNXRUNTIME_NODE_DIR MODEL.onnx HEIGHT WIDTH THREADS RUNS
'use strict';

const fs = require('node:fs');

const kWarmUpRuns = 10;

function median(values) {
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.floor(sorted.length / 2)];
}

async function main() {
  const [moduleDir, model, height, width, threads, runs] = process.argv.slice(2);
  const ort = require(moduleDir);
  const session = await ort.InferenceSession.create(model, {
    intraOpNumThreads: +threads,
    interOpNumThreads: 1,
    executionMode: 'sequential',
    graphOptimizationLevel: 'all',
    enableProfiling: true,
    profileFilePrefix: '/tmp/ort_pose_profile',
  });
  const data = new Float32Array(3 * height * width).map(() => Math.random() * 2 - 1);
  const feeds = {[session.inputNames[0]]: new ort.Tensor('float32', data, [1, 3, +height, +width])};
  const wall = [];
  for (let i = 0; i < kWarmUpRuns + +runs; ++i) {
    const start = process.hrtime.bigint();
    await session.run(feeds);
    if (i >= kWarmUpRuns) wall.push(Number(process.hrtime.bigint() - start) / 1e6);
  }
  session.endProfiling();
  await session.release();
  const file = fs.readdirSync('/tmp').filter((f) => f.startsWith('ort_pose_profile')).sort().pop();
  const events = JSON.parse(fs.readFileSync(`/tmp/${file}`, 'utf8'));
  const nodes = new Map();  // name -> {op, shape, times}
  for (const event of events) {
    if (event.cat !== 'Node' || !event.name.endsWith('_kernel_time')) continue;
    const name = event.name.slice(0, -'_kernel_time'.length);
    if (!nodes.has(name)) {
      const output = (event.args.output_type_shape || [{}])[0];
      nodes.set(name, {op: event.args.op_name, shape: JSON.stringify(Object.values(output)[0] || []),
                       times: []});
    }
    nodes.get(name).times.push(event.dur / 1000);
  }
  fs.unlinkSync(`/tmp/${file}`);
  console.log('node,op,output_shape,median_ms');
  let sum = 0;
  for (const [name, node] of nodes) {
    // The last RUNS runs of each node: the warm-up runs come first.
    const m = median(node.times.slice(-runs));
    sum += m;
    console.log(`${name},${node.op},"${node.shape}",${m.toFixed(4)}`);
  }
  console.log(`# ${threads} thread(s), ${runs} runs: sum of node medians ${sum.toFixed(3)} ms, ` +
              `whole run median ${median(wall).toFixed(3)} ms (profiling on)`);
}

main().catch((error) => {
  process.stderr.write(`ort_pose_profile.js: ${error.stack}\n`);
  process.exit(1);
});
