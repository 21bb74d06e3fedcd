// The page's charts (uPlot): cost and trust radius per trust-region iteration, the object's
// position and orientation error over time (predicted vs executed in MuJoCo), and for planar tasks
// a top view (world x-y) of the object and the robot bodies along the plan.
import uPlot from 'uplot';

const WIDTH = 460;
const HEIGHT = 240;
const COLORS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#e377c2'];

function chart(container, title, options, data) {
  const box = document.createElement('div');
  box.className = 'plot';
  container.appendChild(box);
  return new uPlot({ title, width: WIDTH, height: HEIGHT, ...options }, data, box);
}

function costChart(container, result) {
  const iterations = result.iterations;
  if (iterations.length === 0) return null;
  const x = iterations.map((_, i) => i);
  return chart(container, 'Cost and trust radius per iteration', {
    scales: { x: { time: false }, cost: { distr: 3 }, radius: { distr: 3 } },
    axes: [{ label: 'iteration' }, { scale: 'cost', label: 'cost' },
           { scale: 'radius', side: 1, label: 'trust radius', grid: { show: false } }],
    series: [{ label: 'iteration' },
             { label: 'cost', scale: 'cost', stroke: COLORS[0], width: 2 },
             { label: 'trust radius', scale: 'radius', stroke: COLORS[1], dash: [6, 4] }],
  }, [x, iterations.map((it) => it.cost), iterations.map((it) => it.trust_radius)]);
}

function errorChart(container, result) {
  const { predicted, executed } = result.object.errors;
  const table = (e) => [e.t, e.position_m, e.orientation_deg];
  const data = uPlot.join([table(predicted), table(executed)]);
  return chart(container, 'Object error over time', {
    scales: { x: { time: false } },
    axes: [{ label: 't [s]' }, { scale: 'm', label: 'position error [m]' },
           { scale: 'deg', side: 1, label: 'orientation error [deg]', grid: { show: false } }],
    series: [{ label: 't' },
             { label: 'position, predicted', scale: 'm', stroke: COLORS[0], width: 2,
               spanGaps: true },
             { label: 'orientation, predicted', scale: 'deg', stroke: COLORS[1], width: 2,
               spanGaps: true },
             { label: 'position, MuJoCo', scale: 'm', stroke: COLORS[0], dash: [6, 4],
               spanGaps: true },
             { label: 'orientation, MuJoCo', scale: 'deg', stroke: COLORS[1], dash: [6, 4],
               spanGaps: true }],
  }, data);
}

// Equal x and y spans around all points, so that the top view is not distorted.
function squareRange(paths) {
  const xs = paths.flatMap((p) => p[0]);
  const ys = paths.flatMap((p) => p[1]);
  const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  const half = 0.55 * Math.max(x1 - x0, y1 - y0, 0.02);
  const [cx, cy] = [(x0 + x1) / 2, (y0 + y1) / 2];
  return { x: [cx - half, cx + half], y: [cy - half, cy + half] };
}

function topViewChart(container, result) {
  if (result.object.kind !== 'planar') return null;
  const frames = result.frames;
  const path = (list, row) => [list.map((f) => f.poses[row][0]), list.map((f) => f.poses[row][1])];
  const objectRow = frames.bodies.indexOf(result.object.body);
  const series = [{}];
  const data = [null];
  const add = (label, xy, stroke, dash) => {
    series.push({ label, stroke, dash, width: 2, points: { show: true, size: 4 },
                  facets: [{ scale: 'x', auto: true }, { scale: 'y', auto: true }] });
    data.push(xy);
  };
  add(`${result.object.body}, predicted`, path(frames.predicted, objectRow), COLORS[0]);
  if (frames.executed.length > 0) {
    add(`${result.object.body}, MuJoCo`, path(frames.executed, objectRow), COLORS[0], [6, 4]);
  }
  frames.bodies.forEach((name, row) => {
    if (name === 'world' || row === objectRow || !frames.robot_bodies.includes(name)) return;
    add(name, path(frames.predicted, row), COLORS[2 + (data.length % 5)]);
  });
  const range = squareRange(data.slice(1));
  return chart(container, 'Top view (world x-y)', {
    mode: 2,
    scales: { x: { time: false, range: range.x }, y: { range: range.y } },
    axes: [{ label: 'x [m]' }, { label: 'y [m]' }],
    legend: { live: false },
    series,
  }, data);
}

// Builds the charts in `container`; returns a function that marks time t on the error chart.
export function buildPlots(container, result) {
  costChart(container, result);
  const error = errorChart(container, result);
  topViewChart(container, result);
  return (t) => {
    if (error === null) return;
    error.setCursor({ left: error.valToPos(t, 'x'), top: -1 });
  };
}
