// TOPO chunks made here with draco3d's encoder (spec section 4.2): the
// reference encoder writes only coder 2, so coders 0 and 1 are tested on
// files rebuilt with another TOPO (not a test file).
import draco3d from 'draco3d';
import { listChunks, makeChunk, concat } from './common.mjs';

let encoderModule = null;
async function encoder() {
  if (!encoderModule) encoderModule = await draco3d.createEncoderModule({});
  return encoderModule;
}

/** Draco bytes of the triangles, by the sequential (coder 1) or Edgebreaker method, with
 *  `ids` as a one-component DT_UINT32 POSITION attribute when given (coder 2). */
export async function dracoMesh(triangles, pointCount, method, ids) {
  const M = await encoder();
  const mesh = new M.Mesh();
  const builder = new M.MeshBuilder();
  builder.AddFacesToMesh(mesh, triangles.length / 3, Int32Array.from(triangles));
  // Draco's encoder needs an attribute; for coder 1 it is the identity (distinct
  // values, so that Draco merges no points), which the decoder ignores.
  builder.AddUInt32Attribute(mesh, M.POSITION, pointCount, 1, ids || Uint32Array.from({ length: pointCount }, (_, i) => i));
  const enc = new M.Encoder();
  enc.SetEncodingMethod(method === 'sequential' ? M.MESH_SEQUENTIAL_ENCODING : M.MESH_EDGEBREAKER_ENCODING);
  const out = new M.DracoInt8Array();
  const size = enc.EncodeMeshToDracoBuffer(mesh, out);
  const bytes = new Uint8Array(size);
  for (let i = 0; i < size; i++) bytes[i] = out.GetValue(i) & 0xff;
  M.destroy(out); M.destroy(enc); M.destroy(builder); M.destroy(mesh);
  if (!size) throw new Error('draco3d could not encode the mesh');
  return bytes;
}

export function topoPayload(coder, draco) {
  if (coder === 0) return new Uint8Array([0]);
  const p = new Uint8Array(5 + draco.length);
  p[0] = coder;
  new DataView(p.buffer).setUint32(1, draco.length, true);
  p.set(draco, 5);
  return p;
}

/** The file with its TOPO payload replaced (and HEAD's triangle count set to T when given). */
export function withTopo(bytes, payload, T) {
  const chunks = listChunks(bytes);
  return concat(bytes.subarray(0, 12), ...chunks.map((c) => {
    if (c.type === 'TOPO') return makeChunk('TOPO', bytes[c.header + 8], payload);
    if (c.type === 'HEAD' && T !== undefined) {
      const h = bytes.slice(c.payload, c.payload + c.length);
      new DataView(h.buffer).setUint32(8, T, true);
      return makeChunk('HEAD', bytes[c.header + 8], h);
    }
    return bytes.subarray(c.header, c.next);
  }));
}
