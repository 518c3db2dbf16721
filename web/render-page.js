/*
 * render-page.js: render(state), everything on screen as a function of the state alone: the
 * top bar (session, connection), the error bar and the login form here, the printers' cards,
 * the upload form and the jobs in their own files. The DOM nodes kept between calls are a
 * cache, keyed by printer and by what they show.
 */
import { el, setText, show } from './dom-helpers.js';
import { actions } from './actions.js';
import { dom, initDom } from './page-dom.js';
import { connectionText } from './view.js';
import { renderPrinters } from './render-printer.js';
import { renderUpload } from './render-upload.js';
import { renderJobs, renderJobDetail } from './render-jobs.js';

export function render(s) {
  initDom();
  const loggedIn = s.session.status === 'ok';
  show(dom.boot, s.session.status === 'checking');
  show(dom.login, s.session.status === 'login');
  show(dom.app, loggedIn);
  show(dom.session, loggedIn);
  setText(dom.sessionName, s.session.name ? s.session.name : '');
  setText(dom.conn, connectionText(s));
  dom.conn.dataset.state = s.connection.status;
  renderErrors(s);
  renderLogin(s);
  if (!loggedIn) return;
  renderPrinters(s);
  renderUpload(s);
  renderJobs(s);
  renderJobDetail(s);
}

function renderErrors(s) {
  const sig = JSON.stringify(s.errors);
  show(dom.errorBar, s.errors.length > 0);
  if (dom.errorBar.dataset.sig === sig) return;
  dom.errorBar.dataset.sig = sig;
  dom.errorBar.replaceChildren(
    ...s.errors.map((e) =>
      el('div', { class: 'error-item' },
        el('span', { class: 'error-text', testid: 'error-text' }, e.text + (e.count > 1 ? ' (×' + e.count + ')' : '')),
        el('button', { type: 'button', class: 'error-dismiss', testid: 'error-dismiss', 'aria-label': 'Dismiss', onclick: () => actions.dismissError(e.id) }, '×'))
    )
  );
}

function renderLogin(s) {
  setText(dom.loginError, s.login.error || '');
  show(dom.loginError, !!s.login.error);
  dom.loginSubmit.disabled = s.login.busy;
  setText(dom.loginSubmit, s.login.busy ? 'Logging in…' : 'Log in');
}
