// The data the page shows: from the server's JSON API, or, in a self-contained
// file written by `hoap-evo view --html`, from the JSON inlined in the page.

const inline = document.getElementById('hoap-data');
const bundle = inline ? JSON.parse(inline.textContent) : null;

/** True in a self-contained page (no server behind it). */
export const standalone = bundle !== null;

async function get(path) {
  const response = await fetch(path, { cache: 'no-store' });
  if (!response.ok) {
    let reason = '';
    try { reason = (await response.json()).error || ''; } catch (_) { /* not JSON */ }
    throw new Error(`${path}: HTTP ${response.status} ${reason}`);
  }
  return response.json();
}

export const view = () => (bundle ? Promise.resolve(bundle.view) : get('api/view'));
export const model = () => (bundle ? Promise.resolve(bundle.model) : get('api/model'));
export const motion = () => (bundle ? Promise.resolve(bundle.motion) : get('api/motion'));
export const run = () => (bundle ? Promise.resolve(bundle.run) : get('api/run'));

/** The motion of front member `index`. */
export function member(index) {
  if (!bundle) return get(`api/run/member/${index}`);
  const found = bundle.members.find(([i]) => i === index);
  return found
    ? Promise.resolve(found[1])
    : Promise.reject(new Error(`member ${index} is not in this file`));
}
