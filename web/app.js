/*
 * app.js: zipfabd's web page. Plain ES2020 modules, no framework, no build step; this one
 * boots the page and wires its parts together.
 *
 * Everything on screen is render(state) (render-page.js): a function of the state object
 * (state.js) alone. The network code (net.js, session.js, sync.js, upload.js) changes `state`
 * and calls update(), which renders and then starts whatever the new state needs (effects(),
 * sync.js). The operator's taps go through `actions` (actions.js); those that send a
 * confirmation, a pause or a cancel take two taps (confirm.js).
 * window.zipfab = {state, render, update, actions, view, net, onMessage} is there for tests
 * and harnesses; a page whose <body> has data-noboot does not connect by itself.
 * gcode-layers.js, a classic script loaded before this module, reads and draws the G-code.
 */
import { state, update, onUpdate } from './state.js';
import { net } from './net.js';
import { effects, onMessage } from './sync.js';
import { boot } from './session.js';
import { actions } from './actions.js';
import { view } from './view.js';
import { dom, initDom } from './page-dom.js';
import { render } from './render-page.js';

onUpdate(render, effects);

// The fixed elements' listeners: log out, log in, upload.
function wireForms() {
  initDom();
  dom.logout.addEventListener('click', () => actions.logout());
  dom.loginForm.addEventListener('submit', (ev) => {
    ev.preventDefault();
    actions.login(dom.loginKey.value.trim());
  });
  dom.uploadForm.addEventListener('submit', (ev) => {
    ev.preventDefault();
    actions.upload();
  });
}

window.zipfab = { state: state, render: render, update: update, actions: actions, view: view, net: net, onMessage: onMessage };

function start() {
  wireForms();
  if (document.body && document.body.hasAttribute('data-noboot')) return;
  boot();
}
if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
