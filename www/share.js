// Share: the link to what the page shows, and an <iframe> embed code for a course page.
// The pure part (URLs, sizes, the HTML of the code) is unit-tested by tests/unit/share.test.mjs;
// SharePanel only wires it to the page's panel.

// The embed's size in CSS px: an iframe under 240 px shows no chart, one over 4000 px no page.
export const SIZE = { min: 240, max: 4000 };

/** The absolute link to `href` (a link of the page's own, relative or absolute, resolved
 * against `base`) with `embed=1` and `autorun=1` set or removed as asked. */
export function shareUrl(href, base, { embed, autorun }) {
  const u = new URL(href, base);
  u.hash = '';
  for (const [key, on] of [['embed', embed], ['autorun', autorun]]) {
    if (on) u.searchParams.set(key, '1');
    else u.searchParams.delete(key);
  }
  return u.href;
}

/** A size field's value: an integer number of CSS px in SIZE, or an error naming the field. */
export function parseSize(field, text) {
  const t = String(text).trim();
  if (!/^\d+$/.test(t)) return { error: { field, message: `expected a whole number of pixels, got '${t}'` } };
  const v = Number(t);
  if (v < SIZE.min || v > SIZE.max) return { error: { field, message: `${v} px is outside [${SIZE.min}, ${SIZE.max}]` } };
  return { value: v };
}

// Text inside a double-quoted HTML attribute: & and " must be escaped (a link holds &).
const attr = (s) => String(s).replace(/&/g, '&amp;').replace(/"/g, '&quot;').replace(/</g, '&lt;');

/** The HTML an instructor pastes into a course page. `title` names the frame for screen
 * readers. No `allow` or `sandbox`: the page needs scripts, workers and its own origin's
 * storage, and it sends nothing elsewhere. */
export function embedCode(url, { width, height, title }) {
  return `<iframe src="${attr(url)}" width="${width}" height="${height}" title="${attr(title)}" loading="lazy" style="border:1px solid #d9dde5;border-radius:8px;max-width:100%"></iframe>`;
}

/** The Share panel: a link and an embed code kept up to date with the page (`linkFor()`
 * gives the page's current link, `titleFor()` what it shows), with copy buttons. */
export class SharePanel {
  constructor($, linkFor, titleFor) {
    this.$ = $;
    this.linkFor = linkFor;
    this.titleFor = titleFor;
    this.code = null;
    $('share-open').addEventListener('click', () => this.toggle());
    for (const id of ['share-width', 'share-height', 'share-embed', 'share-autorun']) $(id).addEventListener('input', () => this.refresh());
    $('share-copy-link').addEventListener('click', () => this.copy($('share-link').value, 'link'));
    $('share-copy-code').addEventListener('click', () => this.code && this.copy(this.code, 'embed code'));
  }

  toggle(open = this.$('share-panel').hidden) {
    this.$('share-panel').hidden = !open;
    this.$('share-open').setAttribute('aria-expanded', String(open));
    if (open) this.refresh();
  }

  // Called on open, on every change of its fields, and by the page when its link changes.
  refresh() {
    const $ = this.$;
    if ($('share-panel').hidden) return;
    const autorun = $('share-autorun').checked;
    $('share-link').value = shareUrl(this.linkFor(), location.href, { embed: false, autorun });
    const w = parseSize('share.width', $('share-width').value), h = parseSize('share.height', $('share-height').value);
    const err = w.error || h.error;
    $('share-width').setAttribute('aria-invalid', String(Boolean(w.error)));
    $('share-height').setAttribute('aria-invalid', String(Boolean(h.error)));
    $('share-copy-code').disabled = Boolean(err);
    if (err) {
      this.code = null;
      $('share-code').value = '';
      $('share-msg').textContent = `${err.field}: ${err.message}`;
      return;
    }
    const url = shareUrl(this.linkFor(), location.href, { embed: $('share-embed').checked, autorun });
    this.code = embedCode(url, { width: w.value, height: h.value, title: `Control Playground: ${this.titleFor()}` });
    $('share-code').value = this.code;
    $('share-msg').textContent = '';
  }

  // The clipboard needs a secure context and the page's permission; where it is refused the
  // text is selected in its box for Ctrl+C.
  async copy(text, what) {
    const $ = this.$;
    try {
      await navigator.clipboard.writeText(text);
      $('share-msg').textContent = `Copied the ${what}.`;
    } catch {
      const box = what === 'link' ? $('share-link') : $('share-code');
      box.focus();
      box.select();
      $('share-msg').textContent = `The browser refused the clipboard: the ${what} is selected, press Ctrl+C (⌘C) to copy it.`;
    }
  }
}
