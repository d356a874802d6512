// "Start here": one card per paper for a first visit — its robot, its question, its headline
// experiment and one thing to try. The questions are ours, each a one-sentence reading of what
// the paper sets out to show; the experiments and the claims they test say where in the paper.

import { sizeRobot } from './robot.js';

export const CARDS = [
  {
    paper: 1, plant: 'hybrid-pam', experiment: 'paper1-fig3',
    question: 'Can a two-stage iLQG MPC — a coarse long-horizon plan refined by a short fine one — drive a muscle-and-motor forearm as well as a fine MPC while solving within the 4 ms period?',
    tryThis: 'Watch the solve-time chart against its 4 ms budget line, then compare the strategies’ cost and error columns in the summary.',
  },
  {
    paper: 2, plant: 'triple-pendulum', experiment: 'paper2-cases',
    question: 'Does a hybrid H∞ / sliding-mode controller, its gains tuned by particle swarm, hold a triple inverted pendulum upright under parameter variation, disturbance and noise, against an H2 design?',
    tryThis: 'Compare the torques of the first second across the four cases; then set sim.noise=0.01 (about the noise case’s ±0.6°) in the overrides and see whose torque chatters.',
  },
  {
    paper: 3, plant: 'scara', experiment: 'paper3-line',
    question: 'Does computed torque with predictive PD gains keep a SCARA arm’s tip on a straight line, with and without a 1 N force at the tip?',
    tryThis: 'The fourth chart shows the tip paths: the run whose model ignores the force leaves the line; the torque chart shows what knowing it costs.',
  },
  {
    paper: 4, plant: 'soft-joint', experiment: 'paper4-models',
    question: 'Which identified model of an antagonistic pneumatic soft joint lets a constrained linear MPC at 300 Hz track 30° steps best?',
    tryThis: 'Read the overshoot column beside the thesis’s numbers, then the claims below it: which fail, and the reason given for each.',
  },
  {
    paper: 5, plant: 'direct-drive', experiment: 'paper5-pi-vs-mpc',
    question: 'Does nonlinear MPC by successive linearisation track a direct-drive arm better than a Ziegler–Nichols PI, with and without its torque limits?',
    tryThis: 'Watch the torque chart: the constrained MPC stays inside the limits while the PI saturates; the ISE column ranks them.',
  },
];

/** The cards' elements, for the page's #start list. `picture(canvas, plant)` draws a robot;
 * `link(id)` is the page's link to an experiment; `titleOf(id)` its title. */
export function renderCards(list, { picture, link, titleOf }) {
  list.replaceChildren(...CARDS.map((c) => {
    const li = document.createElement('li');
    li.className = 'start-card';
    li.dataset.experiment = c.experiment;
    // The robot drawing's own size (robot.js lays its pictures out for it), shown smaller.
    const canvas = document.createElement('canvas');
    sizeRobot(canvas);
    canvas.setAttribute('role', 'img');
    canvas.setAttribute('aria-label', `drawing of paper ${c.paper}'s robot`);
    picture(canvas, c.plant);
    const h = Object.assign(document.createElement('h3'), { textContent: `Paper ${c.paper}` });
    const q = Object.assign(document.createElement('p'), { className: 'question', textContent: c.question });
    const t = Object.assign(document.createElement('p'), { className: 'try', textContent: `Try this: ${c.tryThis}` });
    const a = Object.assign(document.createElement('a'), { className: 'open', href: link(c.experiment), textContent: `Open ${c.experiment}` });
    a.title = titleOf(c.experiment);
    li.append(canvas, h, q, t, a);
    return li;
  }));
}
