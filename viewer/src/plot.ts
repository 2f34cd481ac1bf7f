// A live strip chart of the last `seconds`: speed, roll and the four wheel loads.
export class Plot {
  private t: number[] = [];
  private speed: number[] = [];
  private roll: number[] = [];
  private loads: number[][] = [[], [], [], []];
  private ctx: CanvasRenderingContext2D;

  constructor(private canvas: HTMLCanvasElement, private seconds: number) {
    this.ctx = canvas.getContext('2d')!;
  }

  clear(): void {
    this.t = []; this.speed = []; this.roll = []; this.loads = [[], [], [], []];
  }

  /** Adds a sample: time (s), speed (km/h), roll (deg), loads (x static load). */
  push(t: number, speedKmh: number, rollDeg: number, loads: number[]): void {
    if (this.t.length && t < this.t[this.t.length - 1]) this.clear(); // reset / new scene
    this.t.push(t); this.speed.push(speedKmh); this.roll.push(rollDeg);
    loads.forEach((l, i) => this.loads[i].push(l));
    while (this.t.length && this.t[0] < t - this.seconds) {
      this.t.shift(); this.speed.shift(); this.roll.shift(); this.loads.forEach((l) => l.shift());
    }
  }

  draw(): void {
    const { ctx, canvas } = this;
    const W = canvas.width, H = canvas.height;
    ctx.clearRect(0, 0, W, H);
    ctx.font = '10px monospace';
    ctx.strokeStyle = 'rgba(255,255,255,0.25)';
    ctx.beginPath(); ctx.moveTo(0, H / 2); ctx.lineTo(W, H / 2); ctx.stroke();
    if (this.t.length < 2) return;
    const t1 = this.t[this.t.length - 1], t0 = t1 - this.seconds;
    const x = (t: number) => ((t - t0) / this.seconds) * W;
    const line = (vals: number[], lo: number, hi: number, colour: string) => {
      ctx.strokeStyle = colour;
      ctx.beginPath();
      vals.forEach((v, i) => {
        const y = H - ((Math.max(lo, Math.min(hi, v)) - lo) / (hi - lo)) * H;
        if (i === 0) ctx.moveTo(x(this.t[i]), y); else ctx.lineTo(x(this.t[i]), y);
      });
      ctx.stroke();
    };
    line(this.speed, 0, 150, '#ffffff');
    line(this.roll, -45, 45, '#ff6060');
    const lc = ['#60ff60', '#30c0ff', '#ffd040', '#ff80ff'];
    this.loads.forEach((l, i) => line(l, 0, 3, lc[i]));
    ctx.fillStyle = '#fff'; ctx.fillText('speed 0-150 km/h', 4, 11);
    ctx.fillStyle = '#ff6060'; ctx.fillText('roll +-45 deg', 110, 11);
    ctx.fillStyle = '#ccc'; ctx.fillText('loads 0-3x static: FL FR RL RR', 200, 11);
    ctx.fillText('last 10 s', W - 56, H - 4);
  }
}
