/*
 * page-dom.js: the page's fixed elements (index.html), found once by initDom(). The printer
 * cards, the jobs' rows and the journal are made by the render code.
 */

export const dom = {};

export function initDom() {
  if (dom.ready) return;
  const $ = (id) => document.getElementById(id);
  Object.assign(dom, {
    ready: true,
    boot: $('boot'),
    session: $('session'),
    sessionName: $('session-name'),
    conn: $('connection-state'),
    logout: $('logout'),
    errorBar: $('error-bar'),
    login: $('login'),
    loginForm: $('login-form'),
    loginKey: $('login-key'),
    loginError: $('login-error'),
    loginSubmit: $('login-submit'),
    app: $('app'),
    printers: $('printers'),
    uploadForm: $('upload-form'),
    uploadFile: $('upload-file'),
    uploadPrinter: $('upload-printer'),
    uploadMesh: $('upload-mesh'),
    uploadPrint: $('upload-print'),
    uploadSubmit: $('upload-submit'),
    uploadProgress: $('upload-progress'),
    uploadStatus: $('upload-status'),
    jobsBody: $('jobs-body'),
    jobsEmpty: $('jobs-empty'),
    jobDetail: $('job-detail'),
  });
}
