// The page test's steps: step() runs one and prints PASS or FAIL with its time, waitUntil()
// polls, note() prints an indented line under the step. `steps` counts the steps that passed
// and knows when the test is finishing (stopped from outside: a step's failure is not its own).

export const steps = {
  started: Date.now(),
  passed: 0,
  finishing: false,
};

export const seconds = (since) => ((Date.now() - since) / 1000).toFixed(1) + ' s';
export const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
export const note = (text) => console.log('     ' + text);

export async function step(name, fn) {
  const t0 = Date.now();
  try {
    const result = await fn();
    steps.passed++;
    console.log(`PASS ${name} (${seconds(t0)})`);
    return result;
  } catch (err) {
    if (steps.finishing) throw err; // stopped from outside: the cause is printed already
    console.log(`FAIL ${name} (${seconds(t0)})`);
    err.step = name;
    throw err;
  }
}

// Polls `probe` until it returns something truthy; the error names `what` and the last value.
export async function waitUntil(what, probe, timeoutMs = 15_000, intervalMs = 200) {
  const deadline = Date.now() + timeoutMs;
  let last;
  for (;;) {
    try {
      last = await probe();
      if (last) return last;
    } catch (err) {
      last = 'error: ' + err.message.split('\n')[0];
    }
    if (Date.now() > deadline) {
      throw new Error(`timed out after ${timeoutMs / 1000} s waiting for ${what} (last: ${JSON.stringify(last)})`);
    }
    await sleep(intervalMs);
  }
}
