// Share tokens as the core writes them: `xy1.` + base64url (no padding) of raw deflate of
// the scenario JSON (miniz_oxide `compress_to_vec`). Used to craft good and hostile links.
import zlib from 'node:zlib';

export const b64url = (buf) =>
  Buffer.from(buf).toString('base64').replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
export const unb64url = (s) => Buffer.from(s.replace(/-/g, '+').replace(/_/g, '/'), 'base64');

/** The scenario object inside a token. */
export function decodeToken(token) {
  const body = token.replace(/^xy\d+\./, '');
  return JSON.parse(zlib.inflateRawSync(unb64url(body)).toString('utf8'));
}

/** A token for `obj` (JSON.stringify turns NaN and Infinity into null, as serde does). */
export function encodeToken(obj, prefix = 'xy1.') {
  return prefix + b64url(zlib.deflateRawSync(Buffer.from(JSON.stringify(obj), 'utf8')));
}

/** The token in a page URL's `#s=` fragment. */
export function tokenOf(url) {
  const m = /#(?:.*&)?s=([^&]*)/.exec(url);
  return m ? decodeURIComponent(m[1]) : null;
}
