// Real-browser test of the three.js playback (web/MPCALoader.js through
// examples/web/): Debian's Chromium (software GL), driven by puppeteer-core,
// plays files and the displayed mesh's vertex positions (three's
// mesh.getVertexPosition: morph targets and skin applied) are compared with
// the C decoder (web_oracle) within 1e-5 of the sequence's bbox diagonal:
//   GPU path: at frame times (and between frames when the file has no maps;
//             with maps three slerps bone rotations where mpca moves on a
//             straight line, so between frames only the difference is printed);
//             for a time-windowed file also at window borders (frames on
//             both sides, and half-way, where the player shows its CPU mesh);
//   CPU path: at frame times and between frames.
// Files: waves-parts-v4.0 (13 parts, no maps), creature-medium-v2.0 (parts
// with own maps), creature-v1.0 (a global affine map with shear: two bones),
// creature-medium-windows-v3.0 (3 windows) and a biped generated and encoded
// here (--align affine: 4 parts with own maps, blended borders: corrections).
// Also: the canvas is not blank, and the GPU and CPU paths render the same
// picture at a frame time (so the shader's morph/skin evaluation agrees).
//
// Skips (with a message) without /usr/bin/chromium (or MPCA_CHROMIUM), when it
// does not launch, or without the build's binaries (MPCA_TOOLS_DIR, default
// <repo>/build; MPCA_ORACLE, default <repo>/build/tests/web_oracle).
import test from 'node:test';
import assert from 'node:assert/strict';
import http from 'node:http';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { execFileSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';

const HERE = path.dirname( fileURLToPath( import.meta.url ) );
const REPO = path.resolve( HERE, '..', '..' );
const TOOLS = process.env.MPCA_TOOLS_DIR || path.join( REPO, 'build' );
const ORACLE = process.env.MPCA_ORACLE || path.join( REPO, 'build', 'tests', 'web_oracle' );
const CHROMIUM = process.env.MPCA_CHROMIUM || '/usr/bin/chromium';
const TOLERANCE = 1e-5; // of the bbox diagonal
const GEN_PREFIX = '/__generated__/';

const TYPES = {
	'.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.mjs': 'text/javascript; charset=utf-8',
	'.json': 'application/json', '.wasm': 'application/wasm', '.css': 'text/css', '.mpca': 'application/octet-stream',
	'.png': 'image/png',
};

function startServer( generatedDir ) {

	const server = http.createServer( ( req, res ) => {

		let pathname;
		try {

			pathname = decodeURIComponent( new URL( req.url, 'http://x' ).pathname );

		} catch {

			res.writeHead( 400 ).end();
			return;

		}

		const root = pathname.startsWith( GEN_PREFIX ) ? generatedDir : REPO;
		const rel = pathname.startsWith( GEN_PREFIX ) ? pathname.slice( GEN_PREFIX.length ) : pathname;
		const file = path.resolve( root, '.' + path.posix.normalize( '/' + rel ) );
		if ( ! file.startsWith( root + path.sep ) && file !== root ) {

			res.writeHead( 403 ).end();
			return;

		}

		fs.readFile( file, ( err, data ) => {

			if ( err ) {

				res.writeHead( 404, { 'Content-Type': 'text/plain' } ).end( 'not found' );
				return;

			}

			res.writeHead( 200, { 'Content-Type': TYPES[ path.extname( file ) ] || 'application/octet-stream', 'Cache-Control': 'no-store' } );
			res.end( data );

		} );

	} );
	return new Promise( ( resolve ) => server.listen( 0, '127.0.0.1', () => resolve( server ) ) );

}

function readFloats( file ) {

	const b = fs.readFileSync( file );
	return new Float32Array( b.buffer.slice( b.byteOffset, b.byteOffset + b.length ) );

}

// The reference's vertex and frame counts ("N M" from web_oracle frames).
function oracleFrameCounts( file, tmp ) {

	const out = path.join( tmp, 'counts.bin' );
	const [ n, m ] = execFileSync( ORACLE, [ 'frames', file, out ] ).toString().trim().split( /\s+/ ).map( Number );
	fs.rmSync( out, { force: true } );
	return { n, m };

}

function sequenceDiagonal( file, tmp ) {

	const out = path.join( tmp, 'frames.bin' );
	execFileSync( ORACLE, [ 'frames', file, out ] );
	const all = readFloats( out );
	const lo = [ Infinity, Infinity, Infinity ], hi = [ - Infinity, - Infinity, - Infinity ];
	for ( let i = 0; i < all.length; i ++ ) {

		lo[ i % 3 ] = Math.min( lo[ i % 3 ], all[ i ] );
		hi[ i % 3 ] = Math.max( hi[ i % 3 ], all[ i ] );

	}

	return Math.hypot( hi[ 0 ] - lo[ 0 ], hi[ 1 ] - lo[ 1 ], hi[ 2 ] - lo[ 2 ] );

}

function oracleAt( file, seconds, tmp ) {

	const out = path.join( tmp, 'time.bin' );
	execFileSync( ORACLE, [ 'time', file, String( seconds ), out ] );
	return readFloats( out );

}

function maxDistance( a, b ) {

	assert.equal( a.length, b.length );
	let e = 0;
	for ( let i = 0; i < a.length; i += 3 ) e = Math.max( e, Math.hypot( a[ i ] - b[ i ], a[ i + 1 ] - b[ i + 1 ], a[ i + 2 ] - b[ i + 2 ] ) );
	return e;

}

// In the page: the canvas's pixels as [fraction differing from the
// background, and (when `reference` is set) fraction differing from it].
async function canvasStats( page, keep ) {

	return page.evaluate( ( keepIt ) => {

		const app = window.mpcaApp;
		app.render();
		const src = document.querySelector( '#view canvas' );
		const c = document.createElement( 'canvas' );
		c.width = src.width;
		c.height = src.height;
		const ctx = c.getContext( '2d', { willReadFrequently: true } );
		ctx.drawImage( src, 0, 0 );
		const px = ctx.getImageData( 0, 0, c.width, c.height ).data;
		const bg = [ ( app.background >> 16 ) & 255, ( app.background >> 8 ) & 255, app.background & 255 ];
		let differ = 0, vsRef = 0;
		const ref = window.__mpcaReference;
		for ( let i = 0; i < px.length; i += 4 ) {

			if ( Math.abs( px[ i ] - bg[ 0 ] ) + Math.abs( px[ i + 1 ] - bg[ 1 ] ) + Math.abs( px[ i + 2 ] - bg[ 2 ] ) > 24 ) differ ++;
			if ( ref && ref.length === px.length && Math.max( Math.abs( px[ i ] - ref[ i ] ), Math.abs( px[ i + 1 ] - ref[ i + 1 ] ), Math.abs( px[ i + 2 ] - ref[ i + 2 ] ) ) > 32 ) vsRef ++;

		}

		if ( keepIt ) window.__mpcaReference = px;
		const n = px.length / 4;
		return { width: c.width, height: c.height, nonBackground: differ / n, vsReference: ref && ! keepIt ? vsRef / n : null };

	}, keep );

}

test( 'three.js playback in Chromium matches the C decoder', { timeout: 120000 }, async ( t ) => {

	if ( ! fs.existsSync( CHROMIUM ) ) return t.skip( `${CHROMIUM} not found` );
	const binaries = [ ORACLE, path.join( TOOLS, 'mpca-gen' ), path.join( TOOLS, 'mpca-enc' ) ];
	const missing = binaries.filter( ( b ) => ! fs.existsSync( b ) );
	if ( missing.length ) return t.skip( `build binaries missing: ${missing.join( ', ' )} (set MPCA_TOOLS_DIR / MPCA_ORACLE)` );
	let puppeteer;
	try {

		puppeteer = ( await import( 'puppeteer-core' ) ).default;

	} catch ( e ) {

		return t.skip( `puppeteer-core not installed: ${e.message}` );

	}

	const tmp = fs.mkdtempSync( path.join( os.tmpdir(), 'mpca-browser-' ) );
	t.after( () => fs.rmSync( tmp, { recursive: true, force: true } ) );

	// A file with parts that have their own maps and blended borders.
	const pc2 = path.join( tmp, 'biped.pc2' ), biped = path.join( tmp, 'biped-affine.mpca' );
	execFileSync( path.join( TOOLS, 'mpca-gen' ), [ '--kind', 'biped', '-o', pc2, '-f' ], { stdio: 'pipe' } );
	execFileSync( path.join( TOOLS, 'mpca-enc' ), [ pc2, '-o', biped, '--align', 'affine', '-f', '-q' ], { stdio: 'pipe' } );

	const server = await startServer( tmp );
	t.after( () => server.close() );
	const base = `http://127.0.0.1:${server.address().port}`;

	let browser;
	try {

		browser = await puppeteer.launch( {
			executablePath: CHROMIUM,
			headless: true,
			args: [ '--no-sandbox', '--use-gl=angle', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist', '--window-size=800,600' ],
			defaultViewport: { width: 800, height: 600 },
			timeout: 30000,
		} );

	} catch ( e ) {

		return t.skip( `Chromium did not launch: ${e.message.split( '\n' )[ 0 ]}` );

	}

	t.after( () => browser.close() );
	const page = await browser.newPage();
	const errors = [];
	page.on( 'pageerror', ( e ) => errors.push( String( e ) ) );
	page.on( 'console', ( m ) => {

		if ( m.type() === 'error' ) errors.push( m.text() );

	} );

	const files = [
		{ name: 'waves-parts-v4.0', file: path.join( REPO, 'corpus/conformance/waves-parts-v4.0.mpca' ), url: '/corpus/conformance/waves-parts-v4.0.mpca' },
		{ name: 'creature-medium-v2.0', file: path.join( REPO, 'corpus/conformance/creature-medium-v2.0.mpca' ), url: '/corpus/conformance/creature-medium-v2.0.mpca' },
		{ name: 'creature-v1.0', file: path.join( REPO, 'corpus/conformance/creature-v1.0.mpca' ), url: '/corpus/conformance/creature-v1.0.mpca' },
		{ name: 'creature-medium-windows-v3.0', file: path.join( REPO, 'corpus/conformance/creature-medium-windows-v3.0.mpca' ), url: '/corpus/conformance/creature-medium-windows-v3.0.mpca' },
		{ name: 'biped-r16f60-maps-v5.0', file: path.join( REPO, 'corpus/conformance/biped-r16f60-maps-v5.0.mpca' ), url: '/corpus/conformance/biped-r16f60-maps-v5.0.mpca' },
		{ name: 'biped (generated, --align affine)', file: biped, url: GEN_PREFIX + path.basename( biped ) },
	];

	let first = true;
	const report = [];
	for ( const entry of files ) {

		await t.test( entry.name, async () => {

			const diagonal = sequenceDiagonal( entry.file, tmp );
			let summary;
			if ( first ) {

				await page.goto( `${base}/examples/web/index.html?file=${encodeURIComponent( entry.url )}`, { waitUntil: 'load' } );
				await page.waitForFunction( () => window.mpcaApp && window.mpcaApp.ready, { timeout: 30000 } );
				await page.evaluate( () => window.mpcaApp.ready );
				summary = await page.evaluate( () => window.mpcaApp.summary() );
				first = false;

			} else {

				summary = await page.evaluate( ( url ) => window.mpcaApp.loadUrl( url, 'auto' ), entry.url );

			}

			const { frameCount: frames, framesPerSecond: fps } = summary.info;
			const duration = ( frames - 1 ) / fps;
			// Window borders (version 3): the last frame of a window, the first
			// of the next and half-way between (where the two windows' frames are
			// joined by the decoder's straight line).
			const borders = summary.windowFirstFrames.slice( 1 );
			const frameTimes = [ ...new Set( [ 0, 1, Math.floor( frames / 2 ), frames - 1, ...borders.flatMap( ( f ) => [ f - 1, f ] ) ] ) ].map( ( f ) => f / fps );
			const betweenTimes = [ 2.5 / fps, 0.37 * duration ];
			const gapTimes = borders.map( ( f ) => ( f - 0.5 ) / fps );
			const errorsOf = async ( times ) => {

				const out = [];
				for ( const s of times ) {

					const shown = await page.evaluate( ( sec ) => {

						window.mpcaApp.setTime( sec );
						return window.mpcaApp.positions();

					}, s );
					out.push( maxDistance( shown, oracleAt( entry.file, s, tmp ) ) / diagonal );

				}

				return out;

			};

			const line = { file: entry.name, auto: summary.mode, reason: summary.reason };
			const modes = [ 'gpu', 'cpu' ];
			for ( const mode of modes ) {

				const s = await page.evaluate( ( url, m ) => window.mpcaApp.loadUrl( url, m ), entry.url, mode );
				assert.equal( s.mode, mode, `${entry.name}: ${mode} path not built (${s.reason})` );
				const atFrames = await errorsOf( frameTimes );
				const between = await errorsOf( betweenTimes );
				const gaps = await errorsOf( gapTimes );
				const exactBetween = mode === 'cpu' || s.jointCount === 0;
				line[ mode ] = {
					atFrames: Math.max( ...atFrames ), between: Math.max( ...between ),
					...( gaps.length ? { windowBorders: Math.max( ...gaps ) } : {} ),
					targets: s.morphTargetCount, corrections: s.correctionTargets, joints: s.jointCount,
				};
				for ( const e of gaps ) assert.ok( e <= TOLERANCE, `${entry.name} ${mode}: ${e.toExponential( 2 )} of the diagonal between two windows` );
				for ( const e of atFrames ) assert.ok( e <= TOLERANCE, `${entry.name} ${mode}: ${e.toExponential( 2 )} of the diagonal at a frame time` );
				if ( exactBetween ) for ( const e of between ) assert.ok( e <= TOLERANCE, `${entry.name} ${mode}: ${e.toExponential( 2 )} of the diagonal between frames` );
				else for ( const e of between ) assert.ok( e <= 1e-3, `${entry.name} ${mode}: between frames ${e.toExponential( 2 )} of the diagonal (slerp vs straight line; at most 4.5e-4 seen), too large` );

				// The picture: not blank; the GPU and CPU paths draw the same.
				await page.evaluate( ( sec ) => window.mpcaApp.setTime( sec ), frameTimes[ 2 ] );
				const stats = await canvasStats( page, mode === modes[ 0 ] );
				line[ mode ].nonBackground = stats.nonBackground;
				if ( stats.vsReference !== null ) line[ mode ].pixelsVsGpu = stats.vsReference;
				assert.ok( stats.nonBackground > 0.01, `${entry.name} ${mode}: canvas nearly blank (${stats.nonBackground})` );
				if ( stats.vsReference !== null ) {

					assert.ok( stats.vsReference < 0.02, `${entry.name}: GPU and CPU renders differ on ${( 100 * stats.vsReference ).toFixed( 2 )}% of pixels` );
					// ... and the comparison can see motion: frame 0 differs from the middle frame.
					await page.evaluate( () => window.mpcaApp.setTime( 0 ) );
					const moved = await canvasStats( page, false );
					line[ mode ].pixelsFrame0VsMiddle = moved.vsReference;
					assert.ok( moved.vsReference > 0.001, `${entry.name}: frame 0 renders like the middle frame (${moved.vsReference})` );

				}

			}

			await page.screenshot( { path: path.join( tmp, `${entry.name.split( ' ' )[ 0 ]}.png` ) } );
			if ( process.env.MPCA_SCREENSHOT_DIR ) {

				fs.mkdirSync( process.env.MPCA_SCREENSHOT_DIR, { recursive: true } );
				await page.screenshot( { path: path.join( process.env.MPCA_SCREENSHOT_DIR, `${entry.name.split( ' ' )[ 0 ]}.png` ) } );

			}

			report.push( line );
			t.diagnostic( JSON.stringify( line ) );

		} );

	}

	await t.test( 'MPCALoader.loadAsync (the README\'s line) loads a file by URL', async () => {

		const entry = files[ 0 ];
		const got = await page.evaluate( async ( url ) => {

			const { MPCALoader } = await import( '/web/MPCALoader.js' );
			const r = await new MPCALoader().setDecoderPath( '/web/node_modules/three/examples/jsm/libs/draco/' ).loadAsync( url );
			return { n: r.info.vertexCount, m: r.info.frameCount, fps: r.info.framesPerSecond, duration: r.clip.duration,
				positions: r.mesh.geometry.getAttribute( 'position' ).count };

		}, entry.url );
		const ref = oracleFrameCounts( entry.file, tmp );
		assert.equal( got.n, ref.n );
		assert.equal( got.m, ref.m );
		assert.equal( got.positions, ref.n );
		assert.ok( Math.abs( got.duration - ( ref.m - 1 ) / got.fps ) < 1e-9, `clip duration ${got.duration}` );

	} );

	await t.test( "'auto' falls back to the CPU path beyond the GPU limits", async () => {

		const s = await page.evaluate( async () => {

			window.mpcaApp.setLimits( { maxMorphTargets: 16 } );
			try {

				return await window.mpcaApp.loadUrl( '/corpus/conformance/waves-parts-v4.0.mpca', 'auto' );

			} finally {

				window.mpcaApp.resetLimits();

			}

		} );
		assert.equal( s.mode, 'cpu' );
		assert.match( s.reason, /49 morph targets > 16/ );

	} );

	await t.test( 'a file dropped on the page plays', async () => {

		const s = await page.evaluate( async () => {

			const bytes = await ( await fetch( '/corpus/conformance/flag-v4.0.mpca' ) ).arrayBuffer();
			const transfer = new DataTransfer();
			transfer.items.add( new File( [ bytes ], 'flag-v4.0.mpca' ) );
			window.dispatchEvent( new DragEvent( 'drop', { dataTransfer: transfer, bubbles: true, cancelable: true } ) );
			for ( let i = 0; i < 200; i ++ ) {

				const now = window.mpcaApp.summary();
				if ( now && now.info.fileBytes === bytes.byteLength && document.title.startsWith( 'flag-v4.0.mpca' ) ) return { summary: now, info: document.getElementById( 'info' ).textContent };
				await new Promise( ( r ) => setTimeout( r, 50 ) );

			}

			return null;

		} );
		assert.ok( s, 'the dropped file was not loaded' );
		assert.equal( s.summary.mode, 'gpu' );
		const bpvf = ( 8 * s.summary.info.fileBytes / ( s.summary.info.vertexCount * s.summary.info.frameCount ) ).toFixed( 3 );
		assert.ok( s.info.includes( `${bpvf} bpvf` ), s.info );
		const stats = await canvasStats( page, false );
		assert.ok( stats.nonBackground > 0.01, `canvas nearly blank (${stats.nonBackground})` );

	} );

	assert.deepEqual( errors, [], `page errors: ${errors.join( '; ' )}` );
	const gl = await page.evaluate( () => window.mpcaApp.gl() );
	t.diagnostic( `GL: ${JSON.stringify( gl )}` );

} );
