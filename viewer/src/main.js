// contactplan playback page: reads the result embedded in the page (docs/result-format.md,
// version 2), draws the plan in 3D with play/pause and a time slider, and the charts. Exposes
// window.contactplanViewer = {frameCount, frame, setFrame(i), objectWorldPosition()} for tests.
import 'uplot/dist/uPlot.min.css';
import './style.css';
import { buildPlots } from './plots.js';
import { SceneView } from './scene.js';

const SUPPORTED_VERSION = 2;

function element(tag, attributes = {}, text = '') {
  const e = document.createElement(tag);
  Object.assign(e, attributes);
  if (text) e.textContent = text;
  return e;
}

function summary(result) {
  const v = result.validation;
  const verdict = v.success ? 'success' : 'failure';
  return `${result.task} · ${result.planner} (${result.model}) · planner ${result.status} · ` +
         `MuJoCo ${verdict}: ${v.position_error_m.toFixed(4)} m, ` +
         `${v.orientation_error_deg.toFixed(2)}° (tolerance ${v.position_tolerance_m} m, ` +
         `${v.orientation_tolerance_deg}°)`;
}

function toggle(parent, label, checked, onChange) {
  const box = element('input', { type: 'checkbox', checked });
  box.addEventListener('change', () => onChange(box.checked));
  const wrap = element('label');
  wrap.append(box, ` ${label}`);
  parent.appendChild(wrap);
}

function main() {
  const result = JSON.parse(document.getElementById('contactplan-result').textContent);
  const app = document.getElementById('app');
  if (result.version !== SUPPORTED_VERSION) {
    app.textContent = `contactplan result version ${result.version}; this page reads version ` +
                      `${SUPPORTED_VERSION}.`;
    return;
  }
  document.title = `contactplan: ${result.task}`;
  const header = element('header');
  header.append(element('h1', {}, 'contactplan'),
                element('p', { className: result.validation.success ? 'ok' : 'fail' },
                        summary(result)));
  const view = element('div', { id: 'view' });
  const controls = element('div', { id: 'controls' });
  const plots = element('section', { id: 'plots' });
  app.append(header, view, controls, plots);

  const scene = new SceneView(view, result);
  const markTime = buildPlots(plots, result);
  const play = element('button', { id: 'play' }, 'Play');
  const slider = element('input', { id: 'slider', type: 'range', min: 0,
                                    max: scene.frameCount - 1, step: 1, value: 0 });
  const label = element('span', { id: 'time' });
  controls.append(play, slider, label);
  toggle(controls, 'contacts', true, (on) => scene.setVisible('contacts', on));
  toggle(controls, 'impulses', true, (on) => scene.setVisible('impulses', on));
  toggle(controls, 'MuJoCo ghost', true, (on) => scene.setVisible('ghost', on));

  const show = (index) => {
    scene.setFrame(index);
    slider.value = scene.frame;
    const t = result.frames.predicted[scene.frame].t;
    label.textContent = `t = ${t.toFixed(2)} s · frame ${scene.frame + 1}/${scene.frameCount}`;
    markTime(t);
  };
  slider.addEventListener('input', () => show(Number(slider.value)));

  // Playback in real time: frame k is shown at t = k h.
  let playing = false;
  let startTime = 0;
  let startFrame = 0;
  const tick = (now) => {
    if (!playing) return;
    const k = startFrame + Math.floor((now - startTime) / (1000 * result.h));
    if (k >= scene.frameCount) {
      show(scene.frameCount - 1);
      playing = false;
      play.textContent = 'Play';
      return;
    }
    if (k !== scene.frame) show(k);
    requestAnimationFrame(tick);
  };
  play.addEventListener('click', () => {
    playing = !playing;
    play.textContent = playing ? 'Pause' : 'Play';
    if (!playing) return;
    startFrame = scene.frame >= scene.frameCount - 1 ? 0 : scene.frame;
    startTime = performance.now();
    requestAnimationFrame(tick);
  });
  show(0);

  window.contactplanViewer = {
    get frameCount() { return scene.frameCount; },
    get frame() { return scene.frame; },
    setFrame: show,
    objectWorldPosition: () => scene.objectWorldPosition(),
  };
}

main();
