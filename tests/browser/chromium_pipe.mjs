// SPDX-License-Identifier: MIT
// Debian's headless Chromium driven over the DevTools protocol on a pipe (--remote-debugging-pipe:
// JSON messages, each ended by a NUL byte, read by Chromium on fd 3 and written on fd 4), so that a
// browser test needs no driver package and no network port.
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

export const CHROMIUM = process.env.VMP_CHROMIUM || '/usr/bin/chromium';

export class Browser {
  static async launch({ width = 960, height = 600, extraArgs = [] } = {}) {
    const profile = mkdtempSync(join(tmpdir(), 'vmp-chromium-'));
    const args = [
      '--headless', '--no-sandbox', '--no-first-run', '--disable-dev-shm-usage',
      // WebGL on the CPU: Chromium's SwiftShader behind ANGLE (there is no GPU in CI).
      '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      // The machine's network is closed: nothing of Chromium's own may reach out.
      '--disable-background-networking', '--disable-component-update', '--disable-sync', '--disable-quic',
      '--disable-features=Translate,MediaRouter,OptimizationHints',
      `--user-data-dir=${profile}`, `--window-size=${width},${height}`,
      ...extraArgs, '--remote-debugging-pipe', 'about:blank',
    ];
    const child = spawn(CHROMIUM, args, { stdio: ['ignore', 'ignore', 'pipe', 'pipe', 'pipe'] });
    const b = new Browser(child, profile);
    await b.send('Target.setDiscoverTargets', { discover: true });
    return b;
  }

  constructor(child, profile) {
    this.child = child;
    this.profile = profile;
    this.nextId = 1;
    this.pending = new Map();
    this.listeners = [];
    this.stderr = '';
    this.exited = false;
    child.stderr.on('data', (d) => { this.stderr += d; });
    child.on('exit', (code) => {
      this.exited = true;
      for (const { reject } of this.pending.values()) reject(new Error(`chromium exited (${code}): ${this.stderr.slice(-2000)}`));
      this.pending.clear();
    });
    child.on('error', (e) => {
      this.exited = true;
      for (const { reject } of this.pending.values()) reject(new Error(`cannot start ${CHROMIUM}: ${e.message}`));
      this.pending.clear();
    });
    let buffer = '';
    child.stdio[4].on('data', (chunk) => {
      buffer += chunk.toString('utf8');
      let end;
      while ((end = buffer.indexOf('\0')) >= 0) {
        const message = JSON.parse(buffer.slice(0, end));
        buffer = buffer.slice(end + 1);
        this.receive(message);
      }
    });
  }

  receive(m) {
    if (m.id !== undefined && this.pending.has(m.id)) {
      const { resolve, reject, method } = this.pending.get(m.id);
      this.pending.delete(m.id);
      if (m.error) reject(new Error(`${method}: ${m.error.message}`));
      else resolve(m.result);
      return;
    }
    for (const f of this.listeners) f(m);
  }

  send(method, params = {}, sessionId = undefined, timeoutMs = 60000) {
    if (this.exited) return Promise.reject(new Error('chromium is not running'));
    const id = this.nextId++;
    const message = { id, method, params };
    if (sessionId) message.sessionId = sessionId;
    return new Promise((resolve, reject) => {
      const timer = setTimeout(() => {
        this.pending.delete(id);
        reject(new Error(`${method}: no answer in ${timeoutMs} ms`));
      }, timeoutMs);
      this.pending.set(id, {
        method,
        resolve: (r) => { clearTimeout(timer); resolve(r); },
        reject: (e) => { clearTimeout(timer); reject(e); },
      });
      this.child.stdio[3].write(JSON.stringify(message) + '\0');
    });
  }

  // A new tab, with its console messages, uncaught exceptions and log entries collected.
  async newPage() {
    const { targetId } = await this.send('Target.createTarget', { url: 'about:blank' });
    const { sessionId } = await this.send('Target.attachToTarget', { targetId, flatten: true });
    const page = new Page(this, sessionId);
    this.listeners.push((m) => { if (m.sessionId === sessionId) page.event(m); });
    await page.send('Page.enable');
    await page.send('Runtime.enable');
    await page.send('Log.enable');
    return page;
  }

  async close() {
    if (!this.exited) {
      try { await this.send('Browser.close', {}, undefined, 10000); } catch { /* it may exit before answering */ }
      await new Promise((r) => { if (this.exited) r(); else this.child.on('exit', r); setTimeout(r, 10000); });
      if (!this.exited) this.child.kill('SIGKILL');
    }
    rmSync(this.profile, { recursive: true, force: true });
  }
}

class Page {
  constructor(browser, sessionId) {
    this.browser = browser;
    this.sessionId = sessionId;
    this.messages = [];  // {level, text}: every console call, exception and log entry
    this.waiters = [];
  }

  send(method, params = {}) { return this.browser.send(method, params, this.sessionId); }

  event(m) {
    const p = m.params || {};
    if (m.method === 'Runtime.consoleAPICalled') {
      const text = (p.args || []).map((a) => (a.value !== undefined ? String(a.value) : a.description || a.type)).join(' ');
      this.messages.push({ level: p.type, text });
    } else if (m.method === 'Runtime.exceptionThrown') {
      const d = p.exceptionDetails || {};
      this.messages.push({ level: 'error', text: `uncaught: ${(d.exception && d.exception.description) || d.text}` });
    } else if (m.method === 'Log.entryAdded') {
      this.messages.push({ level: p.entry.level, text: `${p.entry.source}: ${p.entry.text}` });
    }
    for (const w of this.waiters.slice()) if (w.method === m.method) { this.waiters.splice(this.waiters.indexOf(w), 1); w.resolve(p); }
  }

  waitFor(method, timeoutMs = 60000) {
    return new Promise((resolve, reject) => {
      const timer = setTimeout(() => reject(new Error(`no ${method} in ${timeoutMs} ms`)), timeoutMs);
      this.waiters.push({ method, resolve: (p) => { clearTimeout(timer); resolve(p); } });
    });
  }

  async goto(url) {
    const loaded = this.waitFor('Page.loadEventFired');
    const r = await this.send('Page.navigate', { url });
    if (r.errorText) throw new Error(`cannot open ${url}: ${r.errorText}`);
    await loaded;
  }

  // The value of a JavaScript expression in the page (promises awaited); throws what it throws.
  async evaluate(expression) {
    const r = await this.send('Runtime.evaluate', { expression, awaitPromise: true, returnByValue: true });
    if (r.exceptionDetails) {
      const d = r.exceptionDetails;
      throw new Error(`${expression}: ${(d.exception && d.exception.description) || d.text}`);
    }
    return r.result.value;
  }

  async screenshot() {
    const r = await this.send('Page.captureScreenshot', { format: 'png' });
    return Buffer.from(r.data, 'base64');
  }
}
