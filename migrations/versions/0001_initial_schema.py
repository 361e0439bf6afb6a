"""Initial schema: trials, conditions, participants, consent, sessions, turns, appraisals, end answers,
policy log and snapshots.

Revision ID: 0001
Revises: 
Create Date: 2025-01-01
"""
from __future__ import annotations

from alembic import op
import sqlalchemy as sa
from sqlalchemy.dialects import postgresql

JSON = sa.JSON().with_variant(postgresql.JSONB(astext_type=sa.Text()), "postgresql")

revision = '0001'
down_revision = None
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table('trials',
    sa.Column('id', sa.String(length=64), nullable=False),
    sa.Column('name', sa.String(length=200), nullable=False),
    sa.Column('domain', sa.String(length=200), nullable=False),
    sa.Column('config', JSON, nullable=False),
    sa.Column('config_digest', sa.String(length=64), nullable=False),
    sa.Column('secret', sa.String(length=128), nullable=False),
    sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
    sa.PrimaryKeyConstraint('id', name=op.f('pk_trials'))
    )
    op.create_table('conditions',
    sa.Column('id', sa.Integer(), autoincrement=True, nullable=False),
    sa.Column('trial_id', sa.String(length=64), nullable=False),
    sa.Column('name', sa.String(length=64), nullable=False),
    sa.Column('learner', sa.String(length=32), nullable=False),
    sa.Column('shaping', sa.String(length=32), nullable=False),
    sa.Column('config', JSON, nullable=False),
    sa.Column('frozen', sa.Boolean(), nullable=False),
    sa.Column('head_seq', sa.Integer(), nullable=False),
    sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
    sa.ForeignKeyConstraint(['trial_id'], ['trials.id'], name=op.f('fk_conditions_trial_id_trials')),
    sa.PrimaryKeyConstraint('id', name=op.f('pk_conditions')),
    sa.UniqueConstraint('trial_id', 'name', name=op.f('uq_conditions_trial_id_name'))
    )
    with op.batch_alter_table('conditions', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_conditions_trial_id'), ['trial_id'], unique=False)

    op.create_table('participants',
    sa.Column('id', sa.Integer(), autoincrement=True, nullable=False),
    sa.Column('trial_id', sa.String(length=64), nullable=False),
    sa.Column('pseudonym', sa.String(length=64), nullable=False),
    sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
    sa.ForeignKeyConstraint(['trial_id'], ['trials.id'], name=op.f('fk_participants_trial_id_trials')),
    sa.PrimaryKeyConstraint('id', name=op.f('pk_participants')),
    sa.UniqueConstraint('trial_id', 'pseudonym', name=op.f('uq_participants_trial_id_pseudonym'))
    )
    with op.batch_alter_table('participants', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_participants_trial_id'), ['trial_id'], unique=False)

    op.create_table('consents',
    sa.Column('id', sa.Integer(), autoincrement=True, nullable=False),
    sa.Column('participant_id', sa.Integer(), nullable=False),
    sa.Column('trial_id', sa.String(length=64), nullable=False),
    sa.Column('version', sa.String(length=64), nullable=False),
    sa.Column('text_digest', sa.String(length=64), nullable=False),
    sa.Column('session_id', sa.String(length=32), nullable=True),
    sa.Column('given_at', sa.DateTime(timezone=True), nullable=False),
    sa.ForeignKeyConstraint(['participant_id'], ['participants.id'], name=op.f('fk_consents_participant_id_participants')),
    sa.ForeignKeyConstraint(['trial_id'], ['trials.id'], name=op.f('fk_consents_trial_id_trials')),
    sa.PrimaryKeyConstraint('id', name=op.f('pk_consents'))
    )
    with op.batch_alter_table('consents', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_consents_participant_id'), ['participant_id'], unique=False)

    op.create_table('policy_snapshots',
    sa.Column('id', sa.Integer(), autoincrement=True, nullable=False),
    sa.Column('condition_id', sa.Integer(), nullable=False),
    sa.Column('kind', sa.String(length=16), nullable=False),
    sa.Column('label', sa.String(length=200), nullable=True),
    sa.Column('seq', sa.Integer(), nullable=False),
    sa.Column('state', JSON, nullable=False),
    sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
    sa.ForeignKeyConstraint(['condition_id'], ['conditions.id'], name=op.f('fk_policy_snapshots_condition_id_conditions')),
    sa.PrimaryKeyConstraint('id', name=op.f('pk_policy_snapshots'))
    )
    with op.batch_alter_table('policy_snapshots', schema=None) as batch_op:
        batch_op.create_index('ix_policy_snapshots_cond_kind_seq', ['condition_id', 'kind', 'seq'], unique=False)

    op.create_table('policy_updates',
    sa.Column('id', sa.Integer(), autoincrement=True, nullable=False),
    sa.Column('condition_id', sa.Integer(), nullable=False),
    sa.Column('seq', sa.Integer(), nullable=False),
    sa.Column('kind', sa.String(length=16), nullable=False),
    sa.Column('session_id', sa.String(length=32), nullable=True),
    sa.Column('turn_index', sa.Integer(), nullable=True),
    sa.Column('payload', JSON, nullable=False),
    sa.Column('accepted', sa.Boolean(), nullable=False),
    sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
    sa.ForeignKeyConstraint(['condition_id'], ['conditions.id'], name=op.f('fk_policy_updates_condition_id_conditions')),
    sa.PrimaryKeyConstraint('id', name=op.f('pk_policy_updates')),
    sa.UniqueConstraint('condition_id', 'seq', name=op.f('uq_policy_updates_condition_id_seq'))
    )
    with op.batch_alter_table('policy_updates', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_policy_updates_condition_id'), ['condition_id'], unique=False)

    op.create_table('sessions',
    sa.Column('id', sa.String(length=32), nullable=False),
    sa.Column('trial_id', sa.String(length=64), nullable=False),
    sa.Column('condition_id', sa.Integer(), nullable=False),
    sa.Column('participant_id', sa.Integer(), nullable=False),
    sa.Column('scenario_id', sa.String(length=64), nullable=True),
    sa.Column('scenario', JSON, nullable=True),
    sa.Column('seed', sa.Integer(), nullable=False),
    sa.Column('dialogue_state', JSON, nullable=False),
    sa.Column('turns', sa.Integer(), nullable=False),
    sa.Column('ended', sa.Boolean(), nullable=False),
    sa.Column('ended_by', sa.String(length=16), nullable=True),
    sa.Column('ended_at', sa.DateTime(timezone=True), nullable=True),
    sa.Column('finalized', sa.Boolean(), nullable=False),
    sa.Column('expired', sa.Boolean(), nullable=False),
    sa.Column('success', sa.Boolean(), nullable=True),
    sa.Column('answered', sa.Boolean(), nullable=False),
    sa.Column('completion_code', sa.String(length=32), nullable=True),
    sa.Column('task_return', sa.Float(), nullable=True),
    sa.Column('started_at', sa.DateTime(timezone=True), nullable=False),
    sa.Column('last_activity_at', sa.DateTime(timezone=True), nullable=False),
    sa.ForeignKeyConstraint(['condition_id'], ['conditions.id'], name=op.f('fk_sessions_condition_id_conditions')),
    sa.ForeignKeyConstraint(['participant_id'], ['participants.id'], name=op.f('fk_sessions_participant_id_participants')),
    sa.ForeignKeyConstraint(['trial_id'], ['trials.id'], name=op.f('fk_sessions_trial_id_trials')),
    sa.PrimaryKeyConstraint('id', name=op.f('pk_sessions'))
    )
    with op.batch_alter_table('sessions', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_sessions_condition_id'), ['condition_id'], unique=False)
        batch_op.create_index('ix_sessions_open_activity', ['finalized', 'last_activity_at'], unique=False)
        batch_op.create_index(batch_op.f('ix_sessions_participant_id'), ['participant_id'], unique=False)
        batch_op.create_index(batch_op.f('ix_sessions_trial_id'), ['trial_id'], unique=False)

    op.create_table('appraisals',
    sa.Column('id', sa.Integer(), autoincrement=True, nullable=False),
    sa.Column('session_id', sa.String(length=32), nullable=False),
    sa.Column('turn_index', sa.Integer(), nullable=False),
    sa.Column('feedback_id', sa.String(length=128), nullable=False),
    sa.Column('value', sa.Integer(), nullable=False),
    sa.Column('late', sa.Boolean(), nullable=False),
    sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
    sa.ForeignKeyConstraint(['session_id'], ['sessions.id'], name=op.f('fk_appraisals_session_id_sessions')),
    sa.PrimaryKeyConstraint('id', name=op.f('pk_appraisals')),
    sa.UniqueConstraint('session_id', 'feedback_id', name=op.f('uq_appraisals_session_id_feedback_id'))
    )
    with op.batch_alter_table('appraisals', schema=None) as batch_op:
        batch_op.create_index('ix_appraisals_turn', ['session_id', 'turn_index'], unique=False)

    op.create_table('end_answers',
    sa.Column('id', sa.Integer(), autoincrement=True, nullable=False),
    sa.Column('session_id', sa.String(length=32), nullable=False),
    sa.Column('task_success', sa.Boolean(), nullable=True),
    sa.Column('rating', sa.Integer(), nullable=True),
    sa.Column('comment', sa.Text(), nullable=True),
    sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
    sa.ForeignKeyConstraint(['session_id'], ['sessions.id'], name=op.f('fk_end_answers_session_id_sessions')),
    sa.PrimaryKeyConstraint('id', name=op.f('pk_end_answers')),
    sa.UniqueConstraint('session_id', name=op.f('uq_end_answers_session_id'))
    )
    op.create_table('turns',
    sa.Column('id', sa.Integer(), autoincrement=True, nullable=False),
    sa.Column('session_id', sa.String(length=32), nullable=False),
    sa.Column('index', sa.Integer(), nullable=False),
    sa.Column('turn_id', sa.String(length=128), nullable=True),
    sa.Column('input_kind', sa.String(length=8), nullable=True),
    sa.Column('user_text', sa.Text(), nullable=True),
    sa.Column('user_nbest', JSON, nullable=True),
    sa.Column('parsed_acts', JSON, nullable=True),
    sa.Column('belief', JSON, nullable=True),
    sa.Column('summary_state', JSON, nullable=True),
    sa.Column('features', JSON, nullable=True),
    sa.Column('mask', JSON, nullable=True),
    sa.Column('action', sa.String(length=32), nullable=True),
    sa.Column('action_index', sa.Integer(), nullable=True),
    sa.Column('explored', sa.Boolean(), nullable=True),
    sa.Column('candidates', JSON, nullable=True),
    sa.Column('system_act', sa.Text(), nullable=False),
    sa.Column('system_text', sa.Text(), nullable=False),
    sa.Column('ended', sa.Boolean(), nullable=False),
    sa.Column('reward', sa.Float(), nullable=True),
    sa.Column('shaped_reward', sa.Float(), nullable=True),
    sa.Column('appraisal', sa.Integer(), nullable=True),
    sa.Column('update_seq', sa.Integer(), nullable=True),
    sa.Column('policy_version', sa.Integer(), nullable=False),
    sa.Column('latency_ms', sa.Float(), nullable=True),
    sa.Column('received_at', sa.DateTime(timezone=True), nullable=False),
    sa.Column('created_at', sa.DateTime(timezone=True), nullable=False),
    sa.ForeignKeyConstraint(['session_id'], ['sessions.id'], name=op.f('fk_turns_session_id_sessions')),
    sa.PrimaryKeyConstraint('id', name=op.f('pk_turns')),
    sa.UniqueConstraint('session_id', 'index', name=op.f('uq_turns_session_id_index')),
    sa.UniqueConstraint('session_id', 'turn_id', name=op.f('uq_turns_session_id_turn_id'))
    )
    with op.batch_alter_table('turns', schema=None) as batch_op:
        batch_op.create_index(batch_op.f('ix_turns_session_id'), ['session_id'], unique=False)



def downgrade() -> None:
    with op.batch_alter_table('turns', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_turns_session_id'))

    op.drop_table('turns')
    op.drop_table('end_answers')
    with op.batch_alter_table('appraisals', schema=None) as batch_op:
        batch_op.drop_index('ix_appraisals_turn')

    op.drop_table('appraisals')
    with op.batch_alter_table('sessions', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_sessions_trial_id'))
        batch_op.drop_index(batch_op.f('ix_sessions_participant_id'))
        batch_op.drop_index('ix_sessions_open_activity')
        batch_op.drop_index(batch_op.f('ix_sessions_condition_id'))

    op.drop_table('sessions')
    with op.batch_alter_table('policy_updates', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_policy_updates_condition_id'))

    op.drop_table('policy_updates')
    with op.batch_alter_table('policy_snapshots', schema=None) as batch_op:
        batch_op.drop_index('ix_policy_snapshots_cond_kind_seq')

    op.drop_table('policy_snapshots')
    with op.batch_alter_table('consents', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_consents_participant_id'))

    op.drop_table('consents')
    with op.batch_alter_table('participants', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_participants_trial_id'))

    op.drop_table('participants')
    with op.batch_alter_table('conditions', schema=None) as batch_op:
        batch_op.drop_index(batch_op.f('ix_conditions_trial_id'))

    op.drop_table('conditions')
    op.drop_table('trials')
