// The one error of the protocol layer: `code` is one of SCHEMA.error_codes (proto/schema.json).
import { SCHEMA } from './schema.js';

export class ProtocolError extends Error {
  constructor(code, message, { refT, refSeq } = {}) {
    if (!(code in SCHEMA.error_codes)) throw new TypeError(`unknown protocol error code ${code}`);
    super(`${code}: ${message}`);
    this.name = 'ProtocolError';
    this.code = code;
    this.detail = message;
    if (refT !== undefined) this.refT = refT;
    if (refSeq !== undefined) this.refSeq = refSeq;
  }
}

export const ERROR_CODES = Object.freeze(Object.keys(SCHEMA.error_codes));
