"""`mbmap completion SHELL`: a completion script generated from the command line's own parser."""
import subprocess
import sys

import pytest


def _commands():
    from mbmap.projects.cli import _parser
    sub = next(a for a in _parser()._actions if a.dest == "command")
    return sorted(sub.choices)


def test_bash_script_is_valid_and_knows_every_command(cli, tmp_path):
    code, out, _ = cli("completion", "bash")
    assert code == 0
    script = tmp_path / "mbmap.bash"
    script.write_text(out)
    assert subprocess.run(["bash", "-n", str(script)]).returncode == 0      # parses as bash
    for command in _commands():
        assert command in out, command
    # the script completes a prefix to the commands that start with it, in a real bash
    probe = (f"source {script}; COMP_WORDS=(mbmap si); COMP_CWORD=1; COMP_LINE='mbmap si'; "
             "COMP_POINT=${#COMP_LINE}; _shtab_mbmap; printf '%s\\n' \"${COMPREPLY[@]}\"")
    words = subprocess.run(["bash", "-c", probe], capture_output=True, text=True).stdout.split()
    assert "simulate" in words and "size" in words and "run" not in words


def test_zsh_script(cli):
    code, out, _ = cli("completion", "zsh")
    assert code == 0 and "#compdef mbmap" in out


def test_without_shtab_says_how_to_install(cli, monkeypatch):
    monkeypatch.setitem(sys.modules, "shtab", None)
    code, _, err = cli("completion", "bash")
    assert code == 2 and "pip install 'mbmap[completion]'" in err


@pytest.mark.parametrize("shell", ["fish", ""])
def test_unknown_shell_is_a_usage_error(cli, shell):
    code, _, err = cli("completion", shell)
    assert code == 64 and "completion" in err
