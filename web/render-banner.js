/*
 * render-banner.js: a printer card's pause banner: what the printer waits for (lay the mesh,
 * clear the bed, resume, recover), big, with the layout image and the two-tap buttons that
 * confirm it. What it says comes from bannerOf() (view.js).
 */
import { el, setText, show, setClass, setAttr } from './dom-helpers.js';
import { armKey, renderTwoTap } from './confirm.js';
import { actions } from './actions.js';
import { bannerOf, CONFIRM_LABELS } from './view.js';

// The banner's elements, into the card c (c.banner is the banner).
export function makeBanner(c, name) {
  c.kicker = el('p', { class: 'banner-kicker' });
  c.title = el('p', { class: 'banner-title' });
  c.todo = el('p', { class: 'banner-todo' });
  c.message = el('p', { class: 'banner-message', testid: 'pause-message' });
  c.attention = el('p', { class: 'banner-attention', testid: 'attention-message' });
  c.layoutImg = el('img', { class: 'banner-layout-img', testid: 'pause-layout', alt: '', decoding: 'async' });
  c.layoutImg.addEventListener('error', () => actions.imageBroken(c.layoutImg.getAttribute('src')));
  c.layoutCaption = el('figcaption', { class: 'banner-layout-caption' });
  c.layout = el('figure', { class: 'banner-layout' }, c.layoutImg, c.layoutCaption);
  c.confirm = el('button', { type: 'button', class: 'btn btn-confirm', testid: 'confirm-button' });
  c.confirm.addEventListener('click', () => actions.tapConfirm(name));
  c.reheat = el('button', { type: 'button', class: 'btn btn-confirm btn-recover', testid: 'recover-reheat' });
  c.reheat.addEventListener('click', () => actions.tapRecover(name, 'reheat'));
  c.rehome = el('button', { type: 'button', class: 'btn btn-confirm btn-recover', testid: 'recover-rehome' });
  c.rehome.addEventListener('click', () => actions.tapRecover(name, 'rehome'));
  c.recover = el('div', { class: 'banner-recover' }, c.reheat, c.rehome);
  c.banner = el('div', { class: 'banner', testid: 'pause-banner', role: 'alert' },
    c.kicker, c.title, c.attention, c.todo, c.message, c.layout, c.confirm, c.recover);
}

export function renderBanner(s, name, c, live) {
  const b = bannerOf(s, name);
  show(c.banner, !!b);
  setClass(c.root, 'waiting', !!b);
  if (!b) return;
  c.banner.dataset.confirm = b.confirm;
  setText(c.kicker, name + ' · ' + b.kicker);
  setClass(c.banner, 'has-layout', !!b.layout);
  setClass(c.banner, 'has-attention', !!b.attention);
  setText(c.title, b.title);
  setText(c.todo, b.todo);
  setText(c.message, b.message);
  show(c.message, !!b.message);
  setText(c.attention, b.attention || '');
  show(c.attention, !!b.attention);
  renderLayout(c, b.layout);
  renderBannerButtons(s, name, c, b, live);
}

function renderLayout(c, layout) {
  show(c.layout, !!layout);
  if (layout) {
    setAttr(c.layoutImg, 'src', layout.url);
    setAttr(c.layoutImg, 'alt', layout.description);
    setText(c.layoutCaption, layout.description);
  } else {
    setAttr(c.layoutImg, 'src', null);
  }
}

// The confirm button, or (the printer needs attention) the recovery buttons.
function renderBannerButtons(s, name, c, b, live) {
  const confirmWords = (CONFIRM_LABELS[b.confirm] || b.confirm).toLowerCase();
  show(c.confirm, !b.attention);
  show(c.recover, !!b.attention);
  if (!b.attention) {
    renderTwoTap(s, c.confirm, armKey(name, b.job, 'confirm:' + b.confirm), b.label, 'Tap again to confirm: ' + confirmWords, live);
    return;
  }
  const can = (r) => b.recover.includes(r);
  show(c.reheat, can('reheat'));
  show(c.rehome, can('rehome'));
  renderTwoTap(s, c.reheat, armKey(name, b.job, 'recover:reheat'), 'Reheat and resume', 'Tap again to confirm: reheat and resume', live);
  renderTwoTap(s, c.rehome, armKey(name, b.job, 'recover:rehome'), 'Re-home and resume', 'Tap again to confirm: re-home and resume', live);
}
