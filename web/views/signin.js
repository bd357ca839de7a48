// The token form, shown when the server answers 401, with why it is shown.
import { signIn } from '../api.js';
import { el, viewBox } from '../dom.js';
import { leaveView } from '../router.js';

// onSignedIn: what to do once the server took the token (start the page again).
export function signInView(why, onSignedIn) {
  leaveView();
  const input = el('input', {
    id: 'token',
    type: 'password',
    autocomplete: 'current-password',
    size: '40',
    required: true,
  });
  const message = el('p', {
    id: 'signin-message',
    class: 'field-error',
    role: 'alert',
    text: why,
    hidden: !why,
  });
  const form = el(
    'form',
    { id: 'signin', class: 'panel' },
    el('h2', { text: 'Sign in' }),
    el('p', {
      text: 'This server needs its token (the file given to lakewatch serve --token-file, or printed by --print-token).',
    }),
    el('label', {}, 'Token ', input),
    ' ',
    el('button', { id: 'sign-in', type: 'submit', text: 'Sign in' }),
    message,
  );
  form.addEventListener('submit', async (e) => {
    e.preventDefault();
    const refused = await signIn(input.value);
    if (refused) {
      message.textContent = refused;
      message.hidden = false;
      return;
    }
    onSignedIn();
  });
  viewBox().replaceChildren(form);
  input.focus();
}
