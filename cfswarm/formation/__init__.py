"""Chapter 4's leader-follower formation study: 15 LPV unicycles on Figure 4.6's graph, coupled or separated design.

The network is stepped in-process (cfswarm.formation.network), flown and recorded by
cfswarm.formation.flight, judged by cfswarm.formation.verdict; the mission file is
cfswarm.formation.mission_file and the commands are in cfswarm.formation.cli.
"""
