// mpca web player: three.js + web/MPCALoader.js. Serve the repository root
// with any static server and open /examples/web/index.html[?file=URL][&mode=auto|gpu|cpu].
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { MPCALoader, gpuLimitsFromRenderer } from '../../web/MPCALoader.js';

const BACKGROUND = 0x1d2127;
const DRACO_PATH = '../../web/node_modules/three/examples/jsm/libs/draco/';

const view = document.getElementById( 'view' );
const ui = {
	play: document.getElementById( 'play' ),
	time: document.getElementById( 'time' ),
	clock: document.getElementById( 'clock' ),
	speed: document.getElementById( 'speed' ),
	mode: document.getElementById( 'mode' ),
	open: document.getElementById( 'open' ),
	info: document.getElementById( 'info' ),
	status: document.getElementById( 'status' ),
	hint: document.getElementById( 'hint' ),
};

const renderer = new THREE.WebGLRenderer( { antialias: true, preserveDrawingBuffer: true } );
renderer.setPixelRatio( Math.min( window.devicePixelRatio, 2 ) );
renderer.setClearColor( BACKGROUND, 1 );
view.appendChild( renderer.domElement );

const scene = new THREE.Scene();
scene.background = new THREE.Color( BACKGROUND );
scene.add( new THREE.HemisphereLight( 0xe8eef5, 0x303840, 1.6 ) );
const sun = new THREE.DirectionalLight( 0xffffff, 2.0 );
sun.position.set( 3, 5, 4 );
scene.add( sun );

const camera = new THREE.PerspectiveCamera( 40, 1, 0.01, 1000 );
camera.position.set( 0, 1, 4 );
const controls = new OrbitControls( camera, renderer.domElement );
controls.enableDamping = true;

const loader = new MPCALoader().setDecoderPath( DRACO_PATH ).setRenderer( renderer );

const state = {
	result: null, mixer: null, action: null, bytes: null, name: '',
	time: 0, duration: 0, playing: true, speed: 1, lastTick: performance.now(),
	fpsFrames: 0, fpsSince: performance.now(), renderFps: 0,
};

function resize() {

	const w = view.clientWidth || 1, h = view.clientHeight || 1;
	renderer.setSize( w, h, false );
	camera.aspect = w / h;
	camera.updateProjectionMatrix();

}

window.addEventListener( 'resize', resize );
resize();

function formatBytes( n ) {

	return n < 1024 ? `${n} B` : n < 1048576 ? `${( n / 1024 ).toFixed( 1 )} KiB` : `${( n / 1048576 ).toFixed( 2 )} MiB`;

}

// Bounding box over a few decoded frames, to frame the camera.
function sequenceBox( decoder ) {

	const info = decoder.info;
	const out = new Float32Array( 3 * info.vertexCount );
	const box = new THREE.Box3();
	const v = new THREE.Vector3();
	const samples = new Set( [ 0, Math.floor( info.frameCount / 3 ), Math.floor( 2 * info.frameCount / 3 ), info.frameCount - 1 ] );
	for ( const f of samples ) {

		decoder.decodeFrame( f, out );
		for ( let i = 0; i < info.vertexCount; i ++ ) box.expandByPoint( v.fromArray( out, 3 * i ) );

	}

	return box;

}

function frameCamera( box ) {

	const center = box.getCenter( new THREE.Vector3() );
	const size = Math.max( box.getSize( new THREE.Vector3() ).length(), 1e-6 );
	controls.target.copy( center );
	camera.near = size / 1000;
	camera.far = size * 100;
	camera.position.copy( center ).add( new THREE.Vector3( 0.35, 0.3, 1 ).normalize().multiplyScalar( size * 1.4 ) );
	camera.updateProjectionMatrix();
	controls.update();

}

function disposeCurrent() {

	if ( ! state.result ) return;
	state.mixer.stopAllAction();
	state.mixer.uncacheRoot( state.result.object );
	scene.remove( state.result.object );
	const materials = new Set();
	state.result.object.traverse( ( o ) => {

		if ( ! o.isMesh ) return;
		o.geometry.dispose();
		materials.add( o.material );
		if ( o.skeleton ) o.skeleton.dispose();

	} );
	for ( const m of materials ) m.dispose();
	state.result = null;

}

// Loads bytes (ArrayBuffer | Uint8Array) with a path mode; returns a summary.
async function loadBytes( bytes, name, mode = ui.mode.value ) {

	ui.status.textContent = `decoding ${name} …`;
	ui.mode.value = mode;
	loader.setMode( mode );
	const t0 = performance.now();
	const result = await loader.parse( bytes );
	const ms = performance.now() - t0;
	disposeCurrent();
	state.bytes = bytes;
	state.name = name;
	state.result = result;
	scene.add( result.object );
	state.mixer = new THREE.AnimationMixer( result.object );
	state.action = state.mixer.clipAction( result.clip );
	state.action.setLoop( THREE.LoopOnce, 1 );
	state.action.clampWhenFinished = true; // the page's own clock loops
	state.action.play();
	state.duration = result.clip.duration;
	state.time = 0;
	ui.time.max = String( state.duration || 1 );
	applyTime();
	frameCamera( sequenceBox( result.decoder ) );
	ui.hint.style.display = 'none';

	const info = result.info;
	const bpvf = 8 * info.fileBytes / ( info.vertexCount * info.frameCount );
	ui.info.textContent = `${name}: mpca ${info.versionMajor}.${info.versionMinor}, ${formatBytes( info.fileBytes )}, ` +
		`${bpvf.toFixed( 3 )} bpvf, ${info.vertexCount} vertices, ${info.triangleCount} triangles, ` +
		`${info.frameCount} frames at ${info.framesPerSecond} fps, K ${info.componentCount}, ${info.partCount} part(s)` +
		( info.windowCount > 1 ? `, ${info.windowCount} windows` : '' );
	ui.status.textContent = `${result.mode.toUpperCase()} path (${result.reason})` +
		( result.mode === 'gpu' ? `, ${result.morphTargetCount} morph targets (${result.correctionTargets || 0} corrections), ${result.jointCount} joints` : '' ) +
		`, decoded in ${ms.toFixed( 0 )} ms`;
	document.title = `${name} — mpca`;
	return summary();

}

async function loadUrl( url, mode ) {

	ui.status.textContent = `fetching ${url} …`;
	const response = await fetch( url );
	if ( ! response.ok ) throw new Error( `${url}: HTTP ${response.status}` );
	return loadBytes( new Uint8Array( await response.arrayBuffer() ), url.split( '/' ).pop(), mode );

}

function summary() {

	const r = state.result;
	if ( ! r ) return null;
	return {
		mode: r.mode, reason: r.reason, info: { ...r.info, metadata: undefined }, duration: state.duration,
		morphTargetCount: r.morphTargetCount, correctionTargets: r.correctionTargets || 0,
		correctionError: r.correctionError || 0, jointCount: r.jointCount, skinned: !! r.mesh.isSkinnedMesh,
		windowFirstFrames: ( r.decoder.windows || [] ).map( ( w ) => w.firstFrame ),
	};

}

function applyTime() {

	if ( ! state.result ) return;
	state.action.enabled = true;
	state.action.paused = false;
	state.action.time = state.time;
	state.mixer.update( 0 );
	state.result.object.updateMatrixWorld( true );
	ui.time.value = String( state.time );
	const fps = state.result.info.framesPerSecond;
	ui.clock.textContent = `${state.time.toFixed( 3 )} s / frame ${( state.time * fps ).toFixed( 1 )} of ${state.result.info.frameCount} · drawing ${state.renderFps.toFixed( 0 )} fps`;

}

function setPlaying( playing ) {

	state.playing = playing;
	ui.play.textContent = playing ? 'Pause' : 'Play';
	state.lastTick = performance.now();

}

ui.play.addEventListener( 'click', () => setPlaying( ! state.playing ) );
ui.time.addEventListener( 'input', () => {

	setPlaying( false );
	state.time = Number( ui.time.value );
	applyTime();

} );
ui.speed.addEventListener( 'change', () => ( state.speed = Number( ui.speed.value ) ) );
ui.mode.addEventListener( 'change', () => {

	if ( state.bytes ) loadBytes( state.bytes, state.name, ui.mode.value ).catch( showError );

} );
ui.open.addEventListener( 'change', () => {

	const file = ui.open.files[ 0 ];
	if ( file ) file.arrayBuffer().then( ( b ) => loadBytes( new Uint8Array( b ), file.name ) ).catch( showError );

} );
window.addEventListener( 'keydown', ( e ) => {

	if ( e.code === 'Space' && e.target === document.body ) {

		e.preventDefault();
		setPlaying( ! state.playing );

	}

} );

// Drag and drop anywhere on the page.
window.addEventListener( 'dragover', ( e ) => {

	e.preventDefault();
	document.body.classList.add( 'dragging' );

} );
window.addEventListener( 'dragleave', ( e ) => {

	if ( e.relatedTarget === null ) document.body.classList.remove( 'dragging' );

} );
window.addEventListener( 'drop', ( e ) => {

	e.preventDefault();
	document.body.classList.remove( 'dragging' );
	const file = e.dataTransfer.files[ 0 ];
	if ( file ) file.arrayBuffer().then( ( b ) => loadBytes( new Uint8Array( b ), file.name ) ).catch( showError );

} );

function showError( e ) {

	console.error( e );
	ui.status.textContent = `error: ${e.message || e}`;

}

function tick( now ) {

	requestAnimationFrame( tick );
	const dt = ( now - state.lastTick ) / 1000;
	state.lastTick = now;
	if ( state.result && state.playing ) {

		state.time += dt * state.speed;
		if ( state.duration > 0 ) state.time %= state.duration;
		else state.time = 0;
		applyTime();

	}

	state.fpsFrames ++;
	if ( now - state.fpsSince > 500 ) {

		state.renderFps = ( 1000 * state.fpsFrames ) / ( now - state.fpsSince );
		state.fpsFrames = 0;
		state.fpsSince = now;

	}

	controls.update();
	renderer.render( scene, camera );

}

requestAnimationFrame( tick );

// For tests and the console: window.mpcaApp.
window.mpcaApp = {
	background: BACKGROUND,
	loadUrl: ( url, mode ) => loadUrl( url, mode ),
	loadBytes: ( bytes, name, mode ) => loadBytes( bytes, name, mode ),
	summary,
	setPlaying,
	// Pauses and shows the mesh at `seconds` (the mixer evaluates the clip).
	setTime( seconds ) {

		setPlaying( false );
		state.time = seconds;
		applyTime();
		renderer.render( scene, camera );

	},
	// The displayed mesh's vertex positions (morphs and skin applied), flat.
	positions() {

		const mesh = state.result.mesh;
		const n = mesh.geometry.attributes.position.count;
		const out = new Array( 3 * n );
		const v = new THREE.Vector3();
		for ( let i = 0; i < n; i ++ ) {

			mesh.getVertexPosition( i, v );
			out[ 3 * i ] = v.x;
			out[ 3 * i + 1 ] = v.y;
			out[ 3 * i + 2 ] = v.z;

		}

		return out;

	},
	render: () => renderer.render( scene, camera ),
	// Overrides the loader's GPU limits for the 'auto' rule (see MPCALoader.js).
	setLimits: ( limits ) => loader.setLimits( limits ).limits,
	resetLimits: () => loader.setLimits( gpuLimitsFromRenderer( renderer ) ).limits,
	gl: () => {

		const gl = renderer.getContext();
		return {
			renderer: gl.getParameter( gl.RENDERER ), maxVertexUniformVectors: gl.getParameter( gl.MAX_VERTEX_UNIFORM_VECTORS ),
			maxArrayTextureLayers: gl.getParameter( gl.MAX_ARRAY_TEXTURE_LAYERS ), maxTextureSize: gl.getParameter( gl.MAX_TEXTURE_SIZE ),
			limits: loader.limits,
		};

	},
	get state() {

		return state;

	},
};

const params = new URLSearchParams( location.search );
if ( params.get( 'mode' ) ) ui.mode.value = params.get( 'mode' );
window.mpcaApp.ready = params.get( 'file' ) ? loadUrl( params.get( 'file' ), ui.mode.value ).catch( ( e ) => {

	showError( e );
	throw e;

} ) : Promise.resolve( null );
