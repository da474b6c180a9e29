// three.js (r187) loader for mpca files: animated meshes with fixed
// connectivity, coded as per-part PCA bases, coefficients and alignment maps.
//
//   import { MPCALoader } from './MPCALoader.js';
//   const loader = new MPCALoader().setDecoderPath( 'node_modules/three/examples/jsm/libs/draco/' );
//   const { object, mesh, clip, decoder, info, mode } = await loader.loadAsync( 'walk.mpca' );
//   scene.add( object );
//   const mixer = new THREE.AnimationMixer( object );
//   mixer.clipAction( clip ).play();           // then mixer.update( dt ) each tick
//
// Two playback paths, both driven by the returned AnimationClip:
//
// 'gpu' — the file's model becomes three.js data that the GPU evaluates
//   (the mapping of spec/gltf_export.md):
//     position attribute   sum_p w_pv mean_pv
//     morph targets        basis j of part p, blend weight folded in
//                          (morphAttributes.position, morphTargetsRelative = true)
//     morph weights track  the coefficients, one LINEAR key per frame at f / fps
//     maps (A|t per frame) two nested bones per distinct map: outer bone
//                          position t, quaternion R Q, scale s; inner bone
//                          quaternion Q^T (A = R P, P = Q diag(s) Q^T), so the
//                          inner bone's world matrix is A exactly; a skin with
//                          one joint per map, each vertex weighted by its
//                          parts' blend weights (four largest maps)
//     correction targets   for vertices blended across joints (linear blend
//                          skinning mixes the maps, mpca mixes the parts'
//                          mapped positions): the per-frame miss, as a
//                          truncated SVD over those vertices, kept until the
//                          largest miss is <= 5e-6 of the bbox diagonal
//                          (limits.correctionTolerance; the export uses 1e-5).
//   Any file with maps (global or per part) is a SkinnedMesh (a global map is
//   a skin with one joint) so that mesh.getVertexPosition() returns the final
//   position. Exact at frame times (float rounding); between frames three.js
//   lerps weights and slerps bone rotations, while mpca_decoder_decode_time
//   moves each vertex on a straight line: identical for files without maps,
//   otherwise a second-order difference (see spec/gltf_export.md, Errors).
//   Unlike the glTF export, weights are not rescaled to [0, 1] (three.js
//   does not clamp them) and near-similarities are only treated as
//   similarities when their scales agree to 1e-6.
//
// 'cpu' — a plain Mesh whose position attribute is rewritten by
//   decoder.decodeTime() (and its normals recomputed) whenever the clip's
//   single track sets mesh.mpcaTime; exactly the decoder's reconstruction at
//   any time, including between frames.
//
// Time-windowed (version 3) files on the GPU path: one such mesh per window
//   (each window has its own parts, bases and maps), shown during its frames;
//   between the last frame of a window and the first of the next a CPU mesh
//   (decodeTime) is shown, as mpca joins the two windows' frames by a straight
//   line there. result.mesh is then the mesh shown at the clip's current time.
//
// 'auto' (default) chooses 'gpu' unless one of these holds (for any window),
// then 'cpu':
//   - morph targets (bases + corrections) > maxMorphTargets: the default is
//     the WebGL2 floor min(MAX_ARRAY_TEXTURE_LAYERS 256, MAX_VERTEX_UNIFORM_VECTORS
//     256 - 64) = 192; setRenderer( renderer ) reads the real limits
//     (min(layers, vertex uniform vectors - 64), since three.js declares
//     `uniform float morphTargetInfluences[count]` and keeps all targets in
//     one RGBA32F array texture);
//   - the morph texture (16 bytes x vertices x targets) > maxMorphTextureBytes
//     (256 MiB) or the geometry needs more texture rows than MAX_TEXTURE_SIZE;
//   - corrections for vertices blended across joints cannot reach 5e-6 of the
//     diagonal with maxCorrectionTargets (256) targets, or the residual
//     matrix's smaller side (3 x blended vertices, or frames) exceeds
//     maxCorrectionSolve (400, a dense Jacobi eigen-solve in JavaScript).
//   result.reason says why 'cpu' was chosen. setMode( 'gpu' ) forces the GPU
//   path (ignoring the limits), setMode( 'cpu' ) always gives the CPU path.
//
// Result: { object (add it to the scene; the AnimationMixer's root), mesh,
//   clip, decoder, info (decoder.info), mode, reason, morphTargetCount,
//   correctionTargets, correctionError (of the diagonal), jointCount }.

import {
	AnimationClip,
	Bone,
	BufferAttribute,
	BufferGeometry,
	FileLoader,
	Float32BufferAttribute,
	Group,
	InterpolateLinear,
	Loader,
	Matrix4,
	Mesh,
	MeshStandardMaterial,
	NumberKeyframeTrack,
	Quaternion,
	QuaternionKeyframeTrack,
	Skeleton,
	SkinnedMesh,
	Uint16BufferAttribute,
	Vector3,
	VectorKeyframeTrack,
	DoubleSide,
} from 'three';
import { createDecoder } from './mpca.js';

const SIMILARITY_SPREAD = 1e-6; // relative spread of singular values treated as a similarity

// ---------------------------------------------------------------- 3x3 linear algebra (row-major arrays of 9)

// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi: returns
// { values: [3], vectors: [9] row-major with eigenvectors as columns }.
function symmetricEigen3( s ) {

	const a = s.slice();
	const v = [ 1, 0, 0, 0, 1, 0, 0, 0, 1 ];
	for ( let sweep = 0; sweep < 50; sweep ++ ) {

		const off = Math.abs( a[ 1 ] ) + Math.abs( a[ 2 ] ) + Math.abs( a[ 5 ] );
		if ( off <= 1e-300 ) break;
		for ( const [ p, q ] of [ [ 0, 1 ], [ 0, 2 ], [ 1, 2 ] ] ) {

			const apq = a[ 3 * p + q ];
			if ( apq === 0 ) continue;
			const app = a[ 3 * p + p ], aqq = a[ 3 * q + q ];
			const theta = ( aqq - app ) / ( 2 * apq );
			const t = Math.sign( theta || 1 ) / ( Math.abs( theta ) + Math.sqrt( theta * theta + 1 ) );
			const c = 1 / Math.sqrt( t * t + 1 ), sn = t * c;
			for ( let k = 0; k < 3; k ++ ) { // A <- A J

				const akp = a[ 3 * k + p ], akq = a[ 3 * k + q ];
				a[ 3 * k + p ] = c * akp - sn * akq;
				a[ 3 * k + q ] = sn * akp + c * akq;

			}

			for ( let k = 0; k < 3; k ++ ) { // A <- J^T A

				const apk = a[ 3 * p + k ], aqk = a[ 3 * q + k ];
				a[ 3 * p + k ] = c * apk - sn * aqk;
				a[ 3 * q + k ] = sn * apk + c * aqk;

			}

			for ( let k = 0; k < 3; k ++ ) {

				const vkp = v[ 3 * k + p ], vkq = v[ 3 * k + q ];
				v[ 3 * k + p ] = c * vkp - sn * vkq;
				v[ 3 * k + q ] = sn * vkp + c * vkq;

			}

		}

	}

	return { values: [ a[ 0 ], a[ 4 ], a[ 8 ] ], vectors: v };

}

function mul3( a, b ) {

	const r = new Array( 9 ).fill( 0 );
	for ( let i = 0; i < 3; i ++ ) for ( let j = 0; j < 3; j ++ ) for ( let k = 0; k < 3; k ++ ) r[ 3 * i + j ] += a[ 3 * i + k ] * b[ 3 * k + j ];
	return r;

}

function transpose3( a ) {

	return [ a[ 0 ], a[ 3 ], a[ 6 ], a[ 1 ], a[ 4 ], a[ 7 ], a[ 2 ], a[ 5 ], a[ 8 ] ];

}

function det3( a ) {

	return a[ 0 ] * ( a[ 4 ] * a[ 8 ] - a[ 5 ] * a[ 7 ] ) - a[ 1 ] * ( a[ 3 ] * a[ 8 ] - a[ 5 ] * a[ 6 ] ) + a[ 2 ] * ( a[ 3 ] * a[ 7 ] - a[ 4 ] * a[ 6 ] );

}

function column( m, j ) {

	return [ m[ j ], m[ 3 + j ], m[ 6 + j ] ];

}

function cross( a, b ) {

	return [ a[ 1 ] * b[ 2 ] - a[ 2 ] * b[ 1 ], a[ 2 ] * b[ 0 ] - a[ 0 ] * b[ 2 ], a[ 0 ] * b[ 1 ] - a[ 1 ] * b[ 0 ] ];

}

function normalize( a ) {

	const l = Math.hypot( a[ 0 ], a[ 1 ], a[ 2 ] );
	return l > 0 ? [ a[ 0 ] / l, a[ 1 ] / l, a[ 2 ] / l ] : null;

}

function fromColumns( c0, c1, c2 ) {

	return [ c0[ 0 ], c1[ 0 ], c2[ 0 ], c0[ 1 ], c1[ 1 ], c2[ 1 ], c0[ 2 ], c1[ 2 ], c2[ 2 ] ];

}

// SVD of a 3x3 matrix: l = U diag(sigma) V^T, sigma descending, U and V orthogonal.
function svd3( l ) {

	const { values, vectors } = symmetricEigen3( mul3( transpose3( l ), l ) );
	const order = [ 0, 1, 2 ].sort( ( i, j ) => values[ j ] - values[ i ] );
	const vcols = order.map( ( i ) => column( vectors, i ) );
	const sigma = order.map( ( i ) => Math.sqrt( Math.max( values[ i ], 0 ) ) );
	const ucols = [];
	for ( let k = 0; k < 3; k ++ ) {

		const v = vcols[ k ];
		const u = [ 0, 1, 2 ].map( ( r ) => l[ 3 * r ] * v[ 0 ] + l[ 3 * r + 1 ] * v[ 1 ] + l[ 3 * r + 2 ] * v[ 2 ] );
		let n = sigma[ k ] > 1e-12 * sigma[ 0 ] ? normalize( u ) : null;
		if ( n !== null ) {

			for ( let j = 0; j < k; j ++ ) { // re-orthogonalise

				const d = n[ 0 ] * ucols[ j ][ 0 ] + n[ 1 ] * ucols[ j ][ 1 ] + n[ 2 ] * ucols[ j ][ 2 ];
				n = [ n[ 0 ] - d * ucols[ j ][ 0 ], n[ 1 ] - d * ucols[ j ][ 1 ], n[ 2 ] - d * ucols[ j ][ 2 ] ];

			}

			n = normalize( n );

		}

		if ( n === null ) { // rank deficient: complete the frame

			if ( k === 2 ) n = normalize( cross( ucols[ 0 ], ucols[ 1 ] ) );
			else {

				const prev = k === 0 ? [ 1, 0, 0 ] : ucols[ 0 ];
				const trial = Math.abs( prev[ 0 ] ) < 0.9 ? [ 1, 0, 0 ] : [ 0, 1, 0 ];
				n = k === 0 ? trial : normalize( cross( prev, trial ) );

			}

		}

		ucols.push( n );

	}

	return { u: fromColumns( ...ucols ), sigma, v: fromColumns( ...vcols ) };

}

const SIGNED_PERMUTATIONS = ( () => {

	const list = [];
	const perms = [ [ 0, 1, 2 ], [ 0, 2, 1 ], [ 1, 0, 2 ], [ 1, 2, 0 ], [ 2, 0, 1 ], [ 2, 1, 0 ] ];
	for ( const p of perms ) for ( let s = 0; s < 8; s ++ ) list.push( { p, signs: [ s & 1 ? - 1 : 1, s & 2 ? - 1 : 1, s & 4 ? - 1 : 1 ] } );
	return list;

} )();

// The proper rotation among q's signed column permutations closest to
// `previous` (trace of previous^T candidate), with s permuted alike.
function closestFrame( previous, q, s ) {

	let best = - Infinity, bestQ = q, bestS = s;
	for ( const { p, signs } of SIGNED_PERMUTATIONS ) {

		const cols = [ 0, 1, 2 ].map( ( k ) => column( q, p[ k ] ).map( ( x ) => x * signs[ k ] ) );
		const c = fromColumns( ...cols );
		if ( det3( c ) < 0 ) continue;
		let score = 0;
		for ( let i = 0; i < 9; i ++ ) score += previous[ i ] * c[ i ];
		if ( score > best ) {

			best = score;
			bestQ = c;
			bestS = p.map( ( k ) => s[ k ] );

		}

	}

	return { q: bestQ, s: bestS };

}

const _m4 = new Matrix4();
const _quat = new Quaternion();

function quaternionOf( r, previous ) {

	_m4.set( r[ 0 ], r[ 1 ], r[ 2 ], 0, r[ 3 ], r[ 4 ], r[ 5 ], 0, r[ 6 ], r[ 7 ], r[ 8 ], 0, 0, 0, 0, 1 );
	_quat.setFromRotationMatrix( _m4 ).normalize();
	const q = [ _quat.x, _quat.y, _quat.z, _quat.w ];
	if ( previous && q[ 0 ] * previous[ 0 ] + q[ 1 ] * previous[ 1 ] + q[ 2 ] * previous[ 2 ] + q[ 3 ] * previous[ 3 ] < 0 ) {

		for ( let k = 0; k < 4; k ++ ) q[ k ] = - q[ k ];

	}

	return q;

}

// Per-frame [A|t] maps (row-major 3x4) -> TRS keys of the outer bone and the
// inner bone's rotation (A = R Q diag(s) Q^T): Float32Arrays.
function decomposeMaps( maps, frames ) {

	const translation = new Float32Array( 3 * frames ), rotation = new Float32Array( 4 * frames );
	const scale = new Float32Array( 3 * frames ), inner = new Float32Array( 4 * frames );
	let previousQ = [ 1, 0, 0, 0, 1, 0, 0, 0, 1 ], previousOuter = null, previousInner = null;
	let shear = false;
	for ( let f = 0; f < frames; f ++ ) {

		const m = maps.subarray( 12 * f, 12 * f + 12 );
		const l = [ m[ 0 ], m[ 1 ], m[ 2 ], m[ 4 ], m[ 5 ], m[ 6 ], m[ 8 ], m[ 9 ], m[ 10 ] ];
		const { u, sigma, v } = svd3( l );
		const d = det3( mul3( u, transpose3( v ) ) ) < 0 ? - 1 : 1;
		const dm = [ 1, 0, 0, 0, 1, 0, 0, 0, d ];
		const r = mul3( mul3( u, dm ), transpose3( v ) ); // proper rotation
		let s = [ sigma[ 0 ], sigma[ 1 ], d * sigma[ 2 ] ];
		let q = v.slice();
		if ( det3( q ) < 0 ) for ( let i = 0; i < 3; i ++ ) q[ 3 * i + 2 ] = - q[ 3 * i + 2 ];
		const size = Math.max( ...s.map( Math.abs ) ), spread = Math.max( ...s ) - Math.min( ...s );
		if ( spread <= SIMILARITY_SPREAD * size && Math.min( ...s ) > 0 ) {

			q = previousQ;
			const mean = ( s[ 0 ] + s[ 1 ] + s[ 2 ] ) / 3;
			s = [ mean, mean, mean ];

		} else {

			( { q, s } = closestFrame( previousQ, q, s ) );
			shear = true;

		}

		previousQ = q;
		translation.set( [ m[ 3 ], m[ 7 ], m[ 11 ] ], 3 * f );
		previousOuter = quaternionOf( mul3( r, q ), previousOuter );
		rotation.set( previousOuter, 4 * f );
		scale.set( s, 3 * f );
		previousInner = quaternionOf( transpose3( q ), previousInner );
		inner.set( previousInner, 4 * f );

	}

	return { translation, rotation, scale, inner, shear };

}

// The world matrix three.js composes for a track at key f (float32 values).
function trackMatrix( track, f, target ) {

	const outer = new Matrix4().compose(
		new Vector3().fromArray( track.translation, 3 * f ),
		new Quaternion().fromArray( track.rotation, 4 * f ),
		new Vector3().fromArray( track.scale, 3 * f ) );
	const inner = new Matrix4().makeRotationFromQuaternion( new Quaternion().fromArray( track.inner, 4 * f ) );
	return target.multiplyMatrices( outer, inner );

}

// Symmetric n x n eigen-decomposition (cyclic Jacobi), a: Float64Array row-major,
// destroyed. Returns { values, vectors (row-major, eigenvectors as columns) }.
function symmetricEigen( a, n ) {

	const v = new Float64Array( n * n );
	for ( let i = 0; i < n; i ++ ) v[ i * n + i ] = 1;
	let total = 0;
	for ( let i = 0; i < n * n; i ++ ) total += a[ i ] * a[ i ];
	for ( let sweep = 0; sweep < 60; sweep ++ ) {

		let off = 0;
		for ( let p = 0; p < n; p ++ ) for ( let q = p + 1; q < n; q ++ ) off += a[ p * n + q ] * a[ p * n + q ];
		if ( off <= 1e-30 * total ) break;
		for ( let p = 0; p < n; p ++ ) {

			for ( let q = p + 1; q < n; q ++ ) {

				const apq = a[ p * n + q ];
				if ( Math.abs( apq ) <= 1e-300 ) continue;
				const theta = ( a[ q * n + q ] - a[ p * n + p ] ) / ( 2 * apq );
				const t = Math.sign( theta || 1 ) / ( Math.abs( theta ) + Math.sqrt( theta * theta + 1 ) );
				const c = 1 / Math.sqrt( t * t + 1 ), s = t * c;
				for ( let k = 0; k < n; k ++ ) {

					const akp = a[ k * n + p ], akq = a[ k * n + q ];
					a[ k * n + p ] = c * akp - s * akq;
					a[ k * n + q ] = s * akp + c * akq;

				}

				for ( let k = 0; k < n; k ++ ) {

					const apk = a[ p * n + k ], aqk = a[ q * n + k ];
					a[ p * n + k ] = c * apk - s * aqk;
					a[ q * n + k ] = s * apk + c * aqk;

				}

				for ( let k = 0; k < n; k ++ ) {

					const vkp = v[ k * n + p ], vkq = v[ k * n + q ];
					v[ k * n + p ] = c * vkp - s * vkq;
					v[ k * n + q ] = s * vkp + c * vkq;

				}

			}

		}

	}

	const values = new Float64Array( n );
	for ( let i = 0; i < n; i ++ ) values[ i ] = a[ i * n + i ];
	return { values, vectors: v };

}

// ---------------------------------------------------------------- the model as three.js data

function mapsEqual( a, b ) {

	if ( a === b ) return true;
	if ( a === null || b === null || a.length !== b.length ) return false;
	for ( let i = 0; i < a.length; i ++ ) if ( a[ i ] !== b[ i ] && ! ( Number.isNaN( a[ i ] ) && Number.isNaN( b[ i ] ) ) ) return false;
	return true;

}

function frameTimes( frames, fps ) {

	const times = new Float32Array( frames );
	for ( let f = 0; f < frames; f ++ ) times[ f ] = f / fps;
	return times;

}

function defaultMaterial() {

	return new MeshStandardMaterial( { color: 0xb8c4d0, roughness: 0.6, metalness: 0.05, flatShading: true, side: DoubleSide } );

}

/**
 * Default GPU limits: the WebGL2 minimums.
 */
export const DEFAULT_GPU_LIMITS = Object.freeze( {
	maxMorphTargets: 192,
	maxTextureSize: 2048,
	maxMorphTextureBytes: 256 * 1024 * 1024,
	maxCorrectionTargets: 256,
	maxCorrectionSolve: 400,
	// Largest miss left by the correction targets, of the bbox diagonal: half
	// the export's 1e-5, leaving room for float rounding in the player.
	correctionTolerance: 5e-6,
} );

/**
 * Reads the GPU limits that matter for the morph path from a WebGLRenderer.
 */
export function gpuLimitsFromRenderer( renderer ) {

	const limits = { ...DEFAULT_GPU_LIMITS };
	const caps = renderer.capabilities;
	const gl = renderer.getContext && renderer.getContext();
	let layers = 256;
	if ( gl && gl.MAX_ARRAY_TEXTURE_LAYERS !== undefined ) layers = gl.getParameter( gl.MAX_ARRAY_TEXTURE_LAYERS ) || 256;
	const uniforms = ( caps && caps.maxVertexUniforms ) || 256;
	limits.maxMorphTargets = Math.max( 0, Math.min( layers, uniforms - 64 ) );
	if ( caps && caps.maxTextureSize ) limits.maxTextureSize = caps.maxTextureSize;
	return limits;

}

/**
 * The CPU path: a Mesh whose position attribute holds decoder.decodeTime( mpcaTime ).
 */
export function buildCPUPlayback( decoder, { material = defaultMaterial(), computeNormals = true, prefix = 'mpca' } = {} ) {

	const info = decoder.info;
	const n = info.vertexCount, frames = info.frameCount, fps = info.framesPerSecond;
	const duration = frames > 1 ? ( frames - 1 ) / fps : 0;
	const geometry = new BufferGeometry();
	const position = new Float32BufferAttribute( new Float32Array( 3 * n ), 3 );
	position.setUsage( 35048 ); // DynamicDrawUsage
	geometry.setAttribute( 'position', position );
	geometry.setIndex( new BufferAttribute( decoder.triangles, 1 ) );
	const mesh = new Mesh( geometry, material );
	mesh.name = `${prefix}_mesh`;
	mesh.frustumCulled = false;
	let current = NaN;
	const apply = ( seconds ) => {

		const t = Math.min( Math.max( Number.isFinite( seconds ) ? seconds : 0, 0 ), duration );
		if ( t === current ) return;
		current = t;
		decoder.decodeTime( t, position.array );
		position.needsUpdate = true;
		if ( computeNormals ) geometry.computeVertexNormals();

	};

	// The clip's track writes this property; the setter decodes at once, so
	// mesh.getVertexPosition() is current right after mixer.update().
	Object.defineProperty( mesh, 'mpcaTime', { get: () => current, set: apply, enumerable: true, configurable: true } );
	apply( 0 );
	geometry.computeBoundingSphere();
	geometry.computeBoundingBox();
	const track = new NumberKeyframeTrack( `${prefix}_mesh.mpcaTime`, [ 0, Math.max( duration, 0 ) ], [ 0, duration ], InterpolateLinear );
	const clip = new AnimationClip( 'mpca', duration, [ track ] );
	const object = new Group();
	object.name = prefix;
	object.add( mesh );
	return { object, mesh, clip, mode: 'cpu', morphTargetCount: 0, correctionTargets: 0, jointCount: 0 };

}

/**
 * Everything the GPU path needs, without creating GPU objects: base positions,
 * morph deltas and weights, bone tracks, skin influences, corrections.
 * Returns { ok: false, reason } when it cannot stay within `limits`.
 */
export function planGPUPlayback( decoder, limits = DEFAULT_GPU_LIMITS, { force = false } = {} ) {

	const info = decoder.info;
	const windows = decoder.windows || [];
	if ( windows.length !== 1 ) return { ok: false, reason: `planGPUPlayback maps one window (the file has ${windows.length}; see buildWindowedGPUPlayback)` };
	const n = info.vertexCount, frames = info.frameCount;
	const parts = windows[ 0 ].parts;

	// Map sources: distinct maps (by value), null = no map.
	const sources = [];
	const partSource = parts.map( ( part ) => {

		const maps = part.maps || null;
		let index = sources.findIndex( ( s ) => mapsEqual( s, maps ) );
		if ( index < 0 ) index = sources.push( maps ) - 1;
		return index;

	} );
	const tracks = sources.map( ( s ) => ( s ? decomposeMaps( s, frames ) : null ) );
	const hasMaps = sources.some( ( s ) => s !== null );

	// Joints: 0 = the static root (identity; no map and vertices of no part),
	// then one per non-null source.
	const jointOfSource = [];
	let jointCount = 1;
	for ( const s of sources ) jointOfSource.push( s ? jointCount ++ : 0 );

	const base = new Float64Array( 3 * n );
	const jointWeights = Array.from( { length: n }, () => [] );
	for ( let p = 0; p < parts.length; p ++ ) {

		const part = parts[ p ];
		const joint = jointOfSource[ partSource[ p ] ];
		for ( let i = 0; i < part.vertices.length; i ++ ) {

			const v = part.vertices[ i ], w = part.weights ? part.weights[ i ] : 1;
			for ( let c = 0; c < 3; c ++ ) base[ 3 * v + c ] += w * part.mean[ 3 * i + c ];
			const jw = jointWeights[ v ];
			const e = jw.find( ( x ) => x[ 0 ] === joint );
			if ( e ) e[ 1 ] += w; else jw.push( [ joint, w ] );

		}

	}

	const skinIndex = new Uint16Array( 4 * n ), skinWeight = new Float32Array( 4 * n );
	const mixed = [];
	for ( let v = 0; v < n; v ++ ) {

		const jw = jointWeights[ v ].sort( ( a, b ) => b[ 1 ] - a[ 1 ] );
		let total = 0;
		for ( let k = 0; k < jw.length && k < 4; k ++ ) total += jw[ k ][ 1 ];
		if ( jw.length === 0 || ! ( total > 0 ) ) {

			skinWeight[ 4 * v ] = 1;
			continue;

		}

		for ( let k = 0; k < jw.length && k < 4; k ++ ) {

			skinIndex[ 4 * v + k ] = jw[ k ][ 0 ];
			skinWeight[ 4 * v + k ] = jw[ k ][ 1 ] / total;

		}

		if ( jw.length > 1 && jw[ 1 ][ 1 ] > 0 ) mixed.push( v );

	}

	// Basis targets (dense, as three.js needs), blend weights folded in.
	const targets = []; // { name, deltas: Float32Array(3n), weights: Float32Array(frames) }
	for ( let p = 0; p < parts.length; p ++ ) {

		const part = parts[ p ];
		const k = part.bases.length;
		for ( let j = 0; j < k; j ++ ) {

			const deltas = new Float32Array( 3 * n );
			const basis = part.bases[ j ];
			for ( let i = 0; i < part.vertices.length; i ++ ) {

				const v = part.vertices[ i ], w = part.weights ? part.weights[ i ] : 1;
				for ( let c = 0; c < 3; c ++ ) deltas[ 3 * v + c ] = w * basis[ 3 * i + c ];

			}

			const weights = new Float32Array( frames );
			for ( let f = 0; f < frames; f ++ ) weights[ f ] = part.coefficients[ f * k + j ];
			targets.push( { name: `part${p}_pc${j}`, deltas, weights } );

		}

	}

	const baseF = Float32Array.from( base );
	const basisTargets = targets.length;
	const textureRows = Math.ceil( n / limits.maxTextureSize );
	if ( ! force ) {

		if ( basisTargets > limits.maxMorphTargets ) return { ok: false, reason: `${basisTargets} morph targets > ${limits.maxMorphTargets} (GPU limit)` };
		if ( textureRows > limits.maxTextureSize ) return { ok: false, reason: `${n} vertices exceed a ${limits.maxTextureSize}^2 morph texture` };

	}

	// Corrections for vertices blended across joints.
	let correctionError = 0, diagonal = 0;
	if ( mixed.length > 0 ) {

		const m = mixed.length, rows = 3 * m;
		const smaller = Math.min( rows, frames );
		if ( smaller > limits.maxCorrectionSolve && ! force ) {

			return { ok: false, reason: `${m} vertices blended across joints over ${frames} frames: correction solve of size ${smaller} > ${limits.maxCorrectionSolve}` };

		}

		// Decoded frames at the blended vertices, and the bbox diagonal.
		const decoded = new Float32Array( 3 * n );
		const lo = [ Infinity, Infinity, Infinity ], hi = [ - Infinity, - Infinity, - Infinity ];
		const residual = new Float64Array( rows * frames ); // row-major rows x frames
		const world = new Array( jointCount );
		const skin = new Matrix4(), inv = new Matrix4();
		for ( let f = 0; f < frames; f ++ ) {

			decoder.decodeFrame( f, decoded );
			for ( let i = 0; i < 3 * n; i ++ ) {

				const x = decoded[ i ];
				if ( x < lo[ i % 3 ] ) lo[ i % 3 ] = x;
				if ( x > hi[ i % 3 ] ) hi[ i % 3 ] = x;

			}

			world[ 0 ] = new Matrix4();
			for ( let s = 0; s < sources.length; s ++ ) if ( tracks[ s ] ) world[ jointOfSource[ s ] ] = trackMatrix( tracks[ s ], f, new Matrix4() );
			for ( let i = 0; i < m; i ++ ) {

				const v = mixed[ i ];
				const local = [ baseF[ 3 * v ], baseF[ 3 * v + 1 ], baseF[ 3 * v + 2 ] ];
				for ( const t of targets ) {

					const w = t.weights[ f ];
					if ( w !== 0 ) for ( let c = 0; c < 3; c ++ ) local[ c ] += w * t.deltas[ 3 * v + c ];

				}

				skin.elements.fill( 0 );
				for ( let k = 0; k < 4; k ++ ) {

					const w = skinWeight[ 4 * v + k ];
					if ( w === 0 ) continue;
					const e = world[ skinIndex[ 4 * v + k ] ].elements;
					for ( let q = 0; q < 16; q ++ ) skin.elements[ q ] += w * e[ q ];

				}

				inv.copy( skin ).invert();
				const x = new Vector3( decoded[ 3 * v ], decoded[ 3 * v + 1 ], decoded[ 3 * v + 2 ] ).applyMatrix4( inv );
				// applyMatrix4 divides by w, which is 1 for an affine skin matrix.
				const wanted = [ x.x, x.y, x.z ];
				for ( let c = 0; c < 3; c ++ ) residual[ ( 3 * i + c ) * frames + f ] = wanted[ c ] - local[ c ];

			}

		}

		diagonal = Math.max( Math.hypot( hi[ 0 ] - lo[ 0 ], hi[ 1 ] - lo[ 1 ], hi[ 2 ] - lo[ 2 ] ), 1e-30 );
		const tolerance = ( limits.correctionTolerance ?? DEFAULT_GPU_LIMITS.correctionTolerance ) * diagonal;

		// Truncated SVD through the eigenvectors of the smaller Gram matrix;
		// each kept pair is (R v) v^T (frames side) or u (u^T R) (rows side).
		const byFrames = frames <= rows;
		const size = byFrames ? frames : rows;
		const gram = new Float64Array( size * size );
		if ( byFrames ) {

			for ( let r = 0; r < rows; r ++ ) {

				const o = r * frames;
				for ( let a = 0; a < frames; a ++ ) {

					const ra = residual[ o + a ];
					if ( ra === 0 ) continue;
					for ( let b = a; b < frames; b ++ ) gram[ a * size + b ] += ra * residual[ o + b ];

				}

			}

		} else {

			for ( let a = 0; a < rows; a ++ ) for ( let b = a; b < rows; b ++ ) {

				let sum = 0;
				for ( let f = 0; f < frames; f ++ ) sum += residual[ a * frames + f ] * residual[ b * frames + f ];
				gram[ a * size + b ] = sum;

			}

		}

		for ( let a = 0; a < size; a ++ ) for ( let b = 0; b < a; b ++ ) gram[ a * size + b ] = gram[ b * size + a ];
		const { values, vectors } = symmetricEigen( gram, size );
		const order = Array.from( { length: size }, ( _, i ) => i ).sort( ( i, j ) => values[ j ] - values[ i ] );
		const left = residual.slice(); // residual minus the kept corrections
		const maxAbs = () => {

			let e = 0;
			for ( let i = 0; i < left.length; i ++ ) e = Math.max( e, Math.abs( left[ i ] ) );
			return e;

		};

		correctionError = maxAbs();
		let kept = 0;
		for ( const k of order ) {

			if ( correctionError <= tolerance ) break;
			if ( kept >= limits.maxCorrectionTargets && ! force ) break;
			if ( ! ( values[ k ] > 0 ) ) break;
			const deltaAt = new Float64Array( rows ), weights = new Float64Array( frames );
			if ( byFrames ) {

				for ( let f = 0; f < frames; f ++ ) weights[ f ] = vectors[ f * size + k ];
				for ( let r = 0; r < rows; r ++ ) {

					let sum = 0;
					for ( let f = 0; f < frames; f ++ ) sum += residual[ r * frames + f ] * weights[ f ];
					deltaAt[ r ] = sum;

				}

			} else {

				for ( let r = 0; r < rows; r ++ ) deltaAt[ r ] = vectors[ r * size + k ];
				for ( let f = 0; f < frames; f ++ ) {

					let sum = 0;
					for ( let r = 0; r < rows; r ++ ) sum += residual[ r * frames + f ] * deltaAt[ r ];
					weights[ f ] = sum;

				}

			}

			// Store as float32 and update the remaining residual with what
			// the GPU will actually add.
			const deltas = new Float32Array( 3 * n ), w32 = Float32Array.from( weights );
			for ( let i = 0; i < m; i ++ ) for ( let c = 0; c < 3; c ++ ) deltas[ 3 * mixed[ i ] + c ] = deltaAt[ 3 * i + c ];
			for ( let i = 0; i < m; i ++ ) for ( let c = 0; c < 3; c ++ ) {

				const d = deltas[ 3 * mixed[ i ] + c ], r = 3 * i + c;
				for ( let f = 0; f < frames; f ++ ) left[ r * frames + f ] -= d * w32[ f ];

			}

			targets.push( { name: `correction${kept}`, deltas, weights: w32 } );
			kept ++;
			correctionError = maxAbs();

		}

		if ( correctionError > tolerance && ! force ) {

			return { ok: false, reason: `corrections for ${m} vertices blended across joints reach ${( correctionError / diagonal ).toExponential( 2 )} of the diagonal with ${kept} targets (tolerance ${limits.correctionTolerance ?? DEFAULT_GPU_LIMITS.correctionTolerance})` };

		}

	}

	if ( ! force ) {

		if ( targets.length > limits.maxMorphTargets ) return { ok: false, reason: `${targets.length} morph targets (with corrections) > ${limits.maxMorphTargets} (GPU limit)` };
		const bytes = 16 * Math.max( n, 1 ) * targets.length;
		if ( bytes > limits.maxMorphTextureBytes ) return { ok: false, reason: `morph texture of ${bytes} bytes > ${limits.maxMorphTextureBytes}` };

	}

	return {
		ok: true, base: baseF, targets, basisTargets, correctionTargets: targets.length - basisTargets,
		correctionError: diagonal > 0 ? correctionError / diagonal : 0, mixedVertices: mixed.length,
		sources, tracks, jointOfSource, jointCount, hasMaps, skinIndex, skinWeight,
	};

}

/**
 * The GPU path from a plan: a Mesh (no maps) or SkinnedMesh with morph
 * targets, bones and the AnimationClip.
 */
export function buildGPUPlayback( decoder, plan, { material = defaultMaterial(), prefix = 'mpca', frameOffset = 0 } = {} ) {

	const info = decoder.info;
	const frames = info.frameCount, fps = info.framesPerSecond;
	const duration = frames > 1 ? ( frames - 1 ) / fps : 0;
	const times = frameTimes( frames, fps );
	if ( frameOffset !== 0 ) for ( let f = 0; f < frames; f ++ ) times[ f ] = ( frameOffset + f ) / fps;

	const geometry = new BufferGeometry();
	geometry.setAttribute( 'position', new Float32BufferAttribute( plan.base, 3 ) );
	geometry.setIndex( new BufferAttribute( decoder.triangles, 1 ) );
	geometry.morphAttributes.position = plan.targets.map( ( t ) => {

		const a = new Float32BufferAttribute( t.deltas, 3 );
		a.name = t.name;
		return a;

	} );
	geometry.morphTargetsRelative = true;
	geometry.computeVertexNormals();
	geometry.computeBoundingBox();
	geometry.computeBoundingSphere();

	const object = new Group();
	object.name = prefix;
	const trackList = [];
	let mesh;
	if ( plan.hasMaps ) {

		geometry.setAttribute( 'skinIndex', new Uint16BufferAttribute( plan.skinIndex, 4 ) );
		geometry.setAttribute( 'skinWeight', new Float32BufferAttribute( plan.skinWeight, 4 ) );
		mesh = new SkinnedMesh( geometry, material );
		const root = new Bone();
		root.name = `${prefix}_root`;
		const bones = [ root ];
		for ( let s = 0; s < plan.sources.length; s ++ ) {

			const track = plan.tracks[ s ];
			if ( ! track ) continue;
			const j = plan.jointOfSource[ s ];
			const outer = new Bone(), inner = new Bone();
			outer.name = `${prefix}_map${j}_outer`;
			inner.name = `${prefix}_map${j}_inner`;
			outer.position.fromArray( track.translation, 0 );
			outer.quaternion.fromArray( track.rotation, 0 );
			outer.scale.fromArray( track.scale, 0 );
			inner.quaternion.fromArray( track.inner, 0 );
			outer.add( inner );
			root.add( outer );
			bones[ j ] = inner;
			trackList.push( new VectorKeyframeTrack( `${outer.name}.position`, times, track.translation ) );
			trackList.push( new QuaternionKeyframeTrack( `${outer.name}.quaternion`, times, track.rotation ) );
			trackList.push( new VectorKeyframeTrack( `${outer.name}.scale`, times, track.scale ) );
			if ( track.shear ) trackList.push( new QuaternionKeyframeTrack( `${inner.name}.quaternion`, times, track.inner ) );

		}

		object.add( root );
		object.add( mesh );
		const skeleton = new Skeleton( bones, bones.map( () => new Matrix4() ) );
		mesh.bind( skeleton, new Matrix4() );

	} else {

		mesh = new Mesh( geometry, material );
		object.add( mesh );

	}

	mesh.name = `${prefix}_mesh`;
	mesh.frustumCulled = false;
	mesh.updateMorphTargets();

	if ( plan.targets.length > 0 ) {

		const count = plan.targets.length;
		const values = new Float32Array( frames * count );
		for ( let t = 0; t < count; t ++ ) {

			const w = plan.targets[ t ].weights;
			for ( let f = 0; f < frames; f ++ ) values[ f * count + t ] = w[ f ];

		}

		trackList.push( new NumberKeyframeTrack( `${prefix}_mesh.morphTargetInfluences`, times, values ) );

	}

	const clip = new AnimationClip( 'mpca', duration, trackList );
	return {
		object, mesh, clip, mode: 'gpu',
		morphTargetCount: plan.targets.length, correctionTargets: plan.correctionTargets,
		correctionError: plan.correctionError, jointCount: plan.hasMaps ? plan.jointCount : 0,
	};

}

/**
 * The GPU path for a time-windowed (version 3) file: one morph/skin mesh per
 * window (its own parts, bases and maps), each shown during its frames, and
 * between the last frame of a window and the first of the next (where mpca
 * moves each vertex on the straight line between two windows' decoded frames)
 * a CPU mesh fed by decoder.decodeTime(). Returns { ok: false, reason } when
 * a window's plan does not fit the limits.
 */
export function buildWindowedGPUPlayback( decoder, limits = DEFAULT_GPU_LIMITS, { force = false, material = defaultMaterial() } = {} ) {

	const info = decoder.info;
	const fps = info.framesPerSecond, frames = info.frameCount;
	const duration = frames > 1 ? ( frames - 1 ) / fps : 0;
	const object = new Group();
	object.name = 'mpca';
	const tracks = [];
	const windows = [];
	let morphTargetCount = 0, correctionTargets = 0, correctionError = 0, jointCount = 0;
	for ( let w = 0; w < decoder.windows.length; w ++ ) {

		const win = decoder.windows[ w ];
		const view = {
			info: { ...info, frameCount: win.frameCount, windowCount: 1 },
			windows: [ win ],
			triangles: decoder.triangles,
			decodeFrame: ( f, out ) => decoder.decodeFrame( win.firstFrame + f, out ),
		};
		const plan = planGPUPlayback( view, limits, { force } );
		if ( ! plan.ok ) return { ok: false, reason: `window ${w}: ${plan.reason}` };
		const built = buildGPUPlayback( view, plan, { material, prefix: `mpca_w${w}`, frameOffset: win.firstFrame } );
		built.object.visible = false;
		object.add( built.object );
		tracks.push( ...built.clip.tracks );
		windows.push( { first: win.firstFrame, last: win.firstFrame + win.frameCount - 1, object: built.object, mesh: built.mesh } );
		morphTargetCount += built.morphTargetCount;
		correctionTargets += built.correctionTargets || 0;
		correctionError = Math.max( correctionError, built.correctionError || 0 );
		jointCount += built.jointCount;

	}

	const gap = buildCPUPlayback( decoder, { material, prefix: 'mpca_gap' } );
	gap.object.visible = false;
	object.add( gap.object );

	let current = NaN, active = null;
	const show = ( seconds ) => {

		const t = Math.min( Math.max( Number.isFinite( seconds ) ? seconds : 0, 0 ), duration );
		if ( t === current ) return;
		current = t;
		const u = t * fps;
		let next = null;
		for ( const win of windows ) if ( u >= win.first && u <= win.last ) next = win;
		for ( const win of windows ) win.object.visible = win === next;
		gap.object.visible = next === null;
		if ( next === null ) gap.mesh.mpcaTime = t; // between two windows: the decoder's straight line
		active = next ? next.mesh : gap.mesh;

	};

	Object.defineProperty( object, 'mpcaTime', { get: () => current, set: show, enumerable: true, configurable: true } );
	show( 0 );
	tracks.push( new NumberKeyframeTrack( 'mpca.mpcaTime', [ 0, duration ], [ 0, duration ], InterpolateLinear ) );
	const clip = new AnimationClip( 'mpca', duration, tracks );
	const result = { ok: true, object, clip, mode: 'gpu', morphTargetCount, correctionTargets, correctionError, jointCount, windows: windows.length };
	// The mesh shown at the clip's current time.
	Object.defineProperty( result, 'mesh', { get: () => active, enumerable: true } );
	return result;

}

/**
 * Builds the playback objects for a decoder. mode: 'auto' | 'gpu' | 'cpu'.
 * Returns { object, mesh, clip, decoder, info, mode, reason, ... }.
 */
export function createMPCAPlayback( decoder, { mode = 'auto', limits = DEFAULT_GPU_LIMITS, material } = {} ) {

	const info = decoder.info;
	let reason = mode === 'cpu' ? 'CPU path requested' : '';
	if ( mode !== 'cpu' ) {

		const why = mode === 'gpu' ? 'GPU path requested' : 'within GPU limits';
		if ( ( decoder.windows || [] ).length > 1 ) {

			const built = buildWindowedGPUPlayback( decoder, limits, { force: mode === 'gpu', material } );
			if ( built.ok ) {

				built.decoder = decoder;
				built.info = info;
				built.reason = `${why}; ${built.windows} windows, the CPU path between windows`;
				return built;

			}

			reason = built.reason;

		} else {

			const plan = planGPUPlayback( decoder, limits, { force: mode === 'gpu' } );
			if ( plan.ok ) return { ...buildGPUPlayback( decoder, plan, { material } ), decoder, info, reason: why };
			reason = plan.reason;

		}

	}

	return { ...buildCPUPlayback( decoder, { material } ), decoder, info, reason };

}

// ---------------------------------------------------------------- Draco (for the file's TOPO chunk)

async function loadDracoModule( loader, path, type ) {

	const fileLoader = new FileLoader( loader.manager );
	fileLoader.setPath( path );
	fileLoader.setWithCredentials( loader.withCredentials );
	fileLoader.setRequestHeader( loader.requestHeader );
	const script = type === 'js' ? 'draco_decoder.js' : 'draco_wasm_wrapper.js';
	fileLoader.setResponseType( 'text' );
	const source = await fileLoader.loadAsync( script );
	let wasmBinary;
	if ( type !== 'js' ) {

		fileLoader.setResponseType( 'arraybuffer' );
		wasmBinary = await fileLoader.loadAsync( 'draco_decoder.wasm' );

	}

	// The Emscripten glue defines a global DracoDecoderModule (UMD); run it in a function scope.
	const factory = new Function( 'exports', 'module', 'define', `${source}\n;return DracoDecoderModule;` )( undefined, undefined, undefined );
	return new Promise( ( resolve, reject ) => {

		const config = { onModuleLoaded: ( draco ) => resolve( draco ), onAbort: reject };
		if ( wasmBinary ) config.wasmBinary = wasmBinary;
		try {

			factory( config );

		} catch ( e ) {

			reject( e );

		}

	} );

}

// ---------------------------------------------------------------- the loader

class MPCALoader extends Loader {

	constructor( manager ) {

		super( manager );
		this.decoderPath = '';
		this.decoderConfig = { type: 'wasm' };
		this.dracoModule = null; // a module or a Promise of one
		this.mode = 'auto';
		this.limits = { ...DEFAULT_GPU_LIMITS };
		this.material = null;

	}

	/** Folder holding three's draco_wasm_wrapper.js + draco_decoder.wasm (or draco_decoder.js). */
	setDecoderPath( path ) {

		this.decoderPath = path;
		return this;

	}

	/** { type: 'wasm' | 'js' } as DRACOLoader. */
	setDecoderConfig( config ) {

		this.decoderConfig = { ...this.decoderConfig, ...config };
		return this;

	}

	/** An initialised Draco decoder module (e.g. await DracoDecoderModule()), or a Promise of one. */
	setDracoDecoderModule( module ) {

		this.dracoModule = module;
		return this;

	}

	/** 'auto' (default), 'gpu' or 'cpu'. */
	setMode( mode ) {

		if ( ! [ 'auto', 'gpu', 'cpu' ].includes( mode ) ) throw new Error( `MPCALoader: unknown mode ${mode}` );
		this.mode = mode;
		return this;

	}

	/** Reads the morph limits of a WebGLRenderer for the 'auto' rule. */
	setRenderer( renderer ) {

		this.limits = { ...this.limits, ...gpuLimitsFromRenderer( renderer ) };
		return this;

	}

	/** Overrides single limits (see DEFAULT_GPU_LIMITS). */
	setLimits( limits ) {

		this.limits = { ...this.limits, ...limits };
		return this;

	}

	setMaterial( material ) {

		this.material = material;
		return this;

	}

	getDracoModule() {

		if ( this.dracoModule === null ) {

			if ( ! this.decoderPath && typeof window !== 'undefined' ) throw new Error( 'MPCALoader: call setDecoderPath() or setDracoDecoderModule() first' );
			this.dracoModule = this.decoderPath ? loadDracoModule( this, this.decoderPath, this.decoderConfig.type ) : Promise.resolve( undefined );

		}

		return Promise.resolve( this.dracoModule );

	}

	load( url, onLoad, onProgress, onError ) {

		const loader = new FileLoader( this.manager );
		loader.setPath( this.path );
		loader.setResponseType( 'arraybuffer' );
		loader.setRequestHeader( this.requestHeader );
		loader.setWithCredentials( this.withCredentials );
		loader.load( url, ( buffer ) => {

			this.parse( buffer ).then( onLoad ).catch( ( e ) => {

				if ( onError ) onError( e ); else console.error( e );
				this.manager.itemError( url );

			} );

		}, onProgress, onError );

	}

	/**
	 * Parses an mpca file (ArrayBuffer or Uint8Array). Returns a Promise of
	 * the playback result; onLoad / onError, when given, are called as well
	 * (DRACOLoader style).
	 */
	parse( data, onLoad, onError ) {

		const promise = ( async () => {

			const bytes = data instanceof Uint8Array ? data : new Uint8Array( data );
			const draco = await this.getDracoModule();
			const decoder = await createDecoder( bytes, draco ? { draco } : {} );
			return createMPCAPlayback( decoder, { mode: this.mode, limits: this.limits, material: this.material || undefined } );

		} )();
		if ( onLoad || onError ) promise.then( onLoad, onError );
		return promise;

	}

	/** Releases the Draco module reference. */
	dispose() {

		this.dracoModule = null;
		return this;

	}

}

export { MPCALoader };
