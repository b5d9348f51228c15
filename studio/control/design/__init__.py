"""RST design: pole placement (the Bezout equation), closed-loop poles, the robust (Youla) design."""
