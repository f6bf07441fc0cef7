// The page's IK solver with its solver trace (trace.ts): reset, body and every solved frame go to the
// sink while one is set (a recording runs). Otherwise a plain pass-through.
import type { BodyCalibration, PoseSolver } from '../engine/types.ts';
import type { SolverTraceSink } from './trace.ts';

export class TracedSolver implements PoseSolver {
  trace: SolverTraceSink | null = null;
  private body: BodyCalibration | null = null;
  constructor(readonly inner: PoseSolver) {}

  reset(): void { this.inner.reset(); this.trace?.traceControl({ type: 'ik-reset' }); }
  setBody(body: BodyCalibration): void {
    this.body = { ...body };
    this.inner.setBody(body);
    this.trace?.traceControl({ type: 'ik-body', body: this.body });
  }
  solve(input: Float64Array, out: Float32Array): void {
    this.inner.solve(input, out);
    this.trace?.ikFrame(input, out);
  }

  /** Starts tracing: records the body in force and resets, so an offline solver can start from the same state. */
  startTrace(sink: SolverTraceSink | null): void {
    this.trace = sink;
    if (!sink) return;
    if (this.body) sink.traceControl({ type: 'ik-body', body: { ...this.body } });
    this.reset();
  }
}
