"""`vogen train`: train DeepVO on KITTI-layout sequences (see vo.deepvo.train)."""
from __future__ import annotations

import click

from vo.tools.vo_common import one_line_command

PROG = "vogen train"


@click.command(cls=one_line_command(PROG), context_settings={"help_option_names": ["-h", "--help"]})
@click.option("--data", required=True, type=click.Path(), help="Dataset root (DATA/sequences/NN, DATA/poses/NN.txt).")
@click.option("--sequences", required=True, help="Training sequences, comma-separated (00,01).")
@click.option("--val", default="", help="Validation sequences, comma-separated; best.pt is chosen on them.")
@click.option("--epochs", type=int, default=10, show_default=True)
@click.option("--img-size", default="64x192", show_default=True,
              help="Network input HxW (multiples of 8, >= 64). The paper: 184x608.")
@click.option("--hidden", type=int, default=256, show_default=True, help="LSTM hidden size (paper: 1000).")
@click.option("--bidirectional", is_flag=True, help="Bidirectional LSTM.")
@click.option("--channels-scale", type=float, default=1.0, show_default=True,
              help="Width multiplier of the conv encoder (1.0 = FlowNetS widths; 0.25-0.5 for CPU runs).")
@click.option("--optimizer", type=click.Choice(["adagrad", "adam", "sgd"]), default="adagrad", show_default=True)
@click.option("--lr", type=float, default=5e-4, show_default=True)
@click.option("--weight-decay", type=float, default=0.0, show_default=True)
@click.option("--batch-size", type=int, default=8, show_default=True)
@click.option("--seq-len", default="5,7", show_default=True, help="Min,max window length in frames (random per window).")
@click.option("--rot-weight", type=float, default=100.0, show_default=True,
              help="Loss = MSE(t) + ROT_WEIGHT * MSE(rotation vector).")
@click.option("--images", default="image_2", show_default=True,
              help="Image folder inside each sequence (image_2, inpainted_2, a weather variant ...).")
@click.option("--hflip", is_flag=True, help="Augment: mirror half the windows horizontally (targets mirrored).")
@click.option("--init-mean/--no-init-mean", default=True, show_default=True,
              help="Start the 6-DoF head's bias at the training set's mean relative pose.")
@click.option("--flownet", type=click.Path(), default=None, help="Local FlowNetS checkpoint for the encoder.")
@click.option("--device", default="auto", show_default=True, help="auto, cpu or cuda.")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--threads", type=int, default=2, show_default=True, help="torch CPU threads.")
@click.option("--time-budget", type=float, default=None, help="Stop after the epoch that passes this many minutes.")
@click.option("--budget-clock", type=click.Choice(["wall", "cpu"]), default="wall", show_default=True,
              help="What --time-budget counts: wall-clock or this process's CPU time.")
@click.option("--resume", is_flag=True, help="Continue the run in --out from its last.pt.")
@click.option("--quiet", is_flag=True, help="No progress bar or per-epoch lines.")
@click.option("--out", required=True, type=click.Path(file_okay=False), help="Run directory.")
def train_command(data, sequences, val, epochs, img_size, hidden, bidirectional, channels_scale, optimizer, lr,
                  weight_decay, batch_size, seq_len, rot_weight, images, hflip, init_mean, flownet, device, seed, threads,
                  time_budget, budget_clock, resume, quiet, out):
    """Train DeepVO (FlowNetS encoder + 2-layer LSTM) on relative SE(3) pose targets."""
    from vo.deepvo.data import parse_img_size, parse_sequences
    from vo.deepvo.errors import VOError
    from vo.deepvo.train import TrainOptions, train

    try:
        lo, hi = (int(v) for v in seq_len.split(","))
    except ValueError:
        raise VOError(f"--seq-len {seq_len!r}: expected MIN,MAX such as 5,7") from None
    for name, v in (("--hidden", hidden), ("--batch-size", batch_size)):
        if v < 1:
            raise VOError(f"{name} {v}: must be >= 1")
    if not channels_scale > 0:
        raise VOError(f"--channels-scale {channels_scale}: must be > 0")
    o = TrainOptions(data=data, sequences=parse_sequences(sequences), out=out,
                     val=parse_sequences(val) if val.strip() else [], epochs=epochs,
                     img_size=parse_img_size(img_size), hidden=hidden, bidirectional=bidirectional,
                     channels_scale=channels_scale, optimizer=optimizer, lr=lr, weight_decay=weight_decay,
                     batch_size=batch_size, seq_len=(lo, hi), rot_weight=rot_weight, images=images,
                     device=device, seed=seed, threads=threads, hflip=hflip, init_mean_motion=init_mean, flownet=flownet, resume=resume,
                     time_budget_s=None if time_budget is None else time_budget * 60.0,
                     budget_clock=budget_clock, progress=not quiet)
    r = train(o)
    h = r["history"][-1]
    click.echo(f"trained {r['epochs_done']} epoch(s): last train loss {h['train'][0]:.6f}, best "
               f"{'val' if o.val else 'train'} loss {r['best']:.6f}; checkpoints in {out}")
    return 0
